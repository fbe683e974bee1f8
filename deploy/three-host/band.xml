<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profile of the band host of the three-host rig (acquisition board 10.77.0.1, tactor
  band 10.77.0.2, desktop 10.77.0.3). Discovery without multicast: every participant announces
  itself by unicast to the three hosts (initial peers), and listens only on its own address.
  Change the addresses to your rig's; keep one file per host. Used through
  FASTRTPS_DEFAULT_PROFILES_FILE (the systemd units) or the qos-profiles flag. The participant
  profile is named "tentacle", so every Tentacle process on the host takes it.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>rig_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>10.77.0.2</address></interfaceWhiteList>
        <maxInitialPeersRange>16</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="tentacle">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>rig_udp</transport_id></userTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>10.77.0.2</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>10.77.0.1</address></udpv4></locator>
            <locator><udpv4><address>10.77.0.2</address></udpv4></locator>
            <locator><udpv4><address>10.77.0.3</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
