// tentacle-test-intruder: the attacker of security_test. A bare Fast DDS participant (none of
// Tentacle's transport, so none of its checks of a security folder) that joins a domain with the
// security files it is given, or none, watches what it discovers, and publishes velocity commands
// (coil at 3 rad/s, enabled) at 100 Hz with exactly control's QoS, as a stranger on the network
// would. Prints one JSON line at the end:
//   {"participant":bool,"writer":bool,"written":N,"matched_readers":N,
//    "participants":[names],"topics":[names]}
//   tentacle-test-intruder --domain N --seconds S [--transport local|loopback]
//     [--identity-ca F --certificate F --key F --permissions-ca F --governance F --permissions F]
#include <chrono>
#include <cstdio>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <nlohmann/json.hpp>

#include "controlPubSubTypes.h"
#include "tentacle/app/cli.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/participant.h"
#include "tentacle/transport/qos_convert.h"
#include "tentacle/transport/qos_table.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

// What the intruder learns of others (never its own participant and endpoints).
class Watcher : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant* self,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
    if (info.info.m_guid.guidPrefix == self->guid().guidPrefix) return;
    std::lock_guard<std::mutex> lock(mutex);
    participants.insert(info.info.m_participantName.to_string());
  }
  void on_subscriber_discovery(fdds::DomainParticipant* self,
                               rtps::ReaderDiscoveryInfo&& info) override {
    if (info.info.guid().guidPrefix == self->guid().guidPrefix) return;
    std::lock_guard<std::mutex> lock(mutex);
    topics.insert(info.info.topicName().to_string());
  }
  void on_publisher_discovery(fdds::DomainParticipant* self,
                              rtps::WriterDiscoveryInfo&& info) override {
    if (info.info.guid().guidPrefix == self->guid().guidPrefix) return;
    std::lock_guard<std::mutex> lock(mutex);
    topics.insert(info.info.topicName().to_string());
  }
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& s) override {
    std::lock_guard<std::mutex> lock(mutex);
    matched = std::max(matched, s.current_count);
  }
  std::mutex mutex;
  std::set<std::string> participants, topics;
  int matched = 0;
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::Cli cli(
      "tentacle-test-intruder",
      "A bare Fast DDS participant that publishes velocity commands (security_test).");
  int domain = 0;
  double seconds = 3.0;
  std::string transport = "local";
  std::string identity_ca, certificate, key, permissions_ca, governance, permissions;
  auto& f = cli.flags();
  f.AddInt("domain", "DDS domain", &domain);
  f.AddDouble("seconds", "how long to publish", &seconds);
  f.AddString("transport", "local | loopback | udp", &transport);
  std::string profiles;
  f.AddString("qos-profiles", "Fast DDS XML with a participant profile 'tentacle' (a host's)",
              &profiles);
  f.AddString("identity-ca", "PKI-DH identity CA certificate (none: unsecured)", &identity_ca);
  f.AddString("certificate", "identity certificate", &certificate);
  f.AddString("key", "identity private key", &key);
  f.AddString("permissions-ca", "permissions CA certificate", &permissions_ca);
  f.AddString("governance", "signed governance", &governance);
  f.AddString("permissions", "signed permissions", &permissions);
  if (auto code = cli.Parse(argc, argv)) return *code;

  nlohmann::json report = {{"participant", false}, {"writer", false}, {"written", 0}};
  Watcher watcher;
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  if (!profiles.empty()) {
    // The network settings of a host of the rig (deploy/three-host/*.xml): its address and peers.
    if (factory->load_XML_profiles_file(profiles) != ReturnCode_t::RETCODE_OK ||
        factory->get_participant_qos_from_profile("tentacle", qos) != ReturnCode_t::RETCODE_OK) {
      std::fprintf(stderr, "intruder: %s has no participant profile 'tentacle'\n",
                   profiles.c_str());
      return 2;
    }
  } else {
    tentacle::transport::ApplyTransport(qos, tentacle::transport::ParseTransport(transport));
  }
  qos.name("intruder");
  if (!identity_ca.empty()) {
    auto& p = qos.properties().properties();
    const auto file = [](const std::string& path) { return "file://" + path; };
    p.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file(identity_ca));
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate", file(certificate));
    p.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file(key));
    p.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca",
                   file(permissions_ca));
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.governance", file(governance));
    p.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions", file(permissions));
    p.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  fdds::DomainParticipant* participant =
      factory->create_participant(domain, qos, &watcher, fdds::StatusMask::none());
  if (participant != nullptr) {
    report["participant"] = true;
    // The listener's discovery callbacks are not status-masked.
    fdds::TypeSupport type(new tentacle::msg::VelocityCommandPubSubType());
    type.register_type(participant);
    const std::string topic_name(tentacle::transport::topic::kVelocityCommand);
    fdds::Topic* topic =
        participant->create_topic(topic_name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::Publisher* publisher = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    fdds::DataWriterQos wqos =
        tentacle::transport::ToWriterQos(tentacle::transport::QosFor(topic_name));
    wqos.data_sharing().off();
    fdds::DataWriter* writer =
        topic != nullptr && publisher != nullptr
            ? publisher->create_datawriter(topic, wqos, &watcher,
                                           fdds::StatusMask::publication_matched())
            : nullptr;
    if (writer != nullptr) {
      report["writer"] = true;
      tentacle::msg::VelocityCommand command;
      command.header().source_id("intruder");
      command.direction(tentacle::msg::DIRECTION_COIL);
      command.velocity_rad_s(3.0F);
      command.activation(1.0F);
      command.enable(true);
      const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
      std::uint64_t sequence = 0;
      while (std::chrono::steady_clock::now() < end) {
        command.header().sequence_number(++sequence);
        command.header().source_time_ns(tentacle::transport::RealtimeNs());
        command.header().origin_time_ns(tentacle::transport::RealtimeNs());
        writer->write(&command);
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      report["written"] = sequence;
    } else {
      std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    }
    participant->delete_contained_entities();
    factory->delete_participant(participant);
  }
  std::lock_guard<std::mutex> lock(watcher.mutex);
  report["matched_readers"] = watcher.matched;
  report["participants"] = watcher.participants;
  report["topics"] = watcher.topics;
  std::printf("%s\n", report.dump().c_str());
  return 0;
}
