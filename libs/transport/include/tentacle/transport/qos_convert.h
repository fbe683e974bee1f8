// Conversion between the QoS table's plain entries and Fast DDS QoS objects.
#pragma once

#include <string>

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "tentacle/transport/qos_table.h"

namespace tentacle::transport {

/// Fast DDS QoS of a table entry. The deadline is left infinite: the transport counts deadline
/// misses itself from the samples' gaps (qos.deadline_ms), without Fast DDS's per-sample timer.
eprosima::fastdds::dds::DataWriterQos ToWriterQos(const TopicQos& qos);
eprosima::fastdds::dds::DataReaderQos ToReaderQos(const TopicQos& qos);

/// The plain view of QoS that came from an XML profile; fields DDS does not carry (nominal rate,
/// assert rate) are kept from `base`.
TopicQos FromWriterQos(const std::string& topic, const eprosima::fastdds::dds::DataWriterQos& qos,
                       const TopicQos& base);
TopicQos FromReaderQos(const std::string& topic, const eprosima::fastdds::dds::DataReaderQos& qos,
                       const TopicQos& base);

}  // namespace tentacle::transport
