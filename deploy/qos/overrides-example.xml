<?xml version="1.0" encoding="UTF-8"?>
<!--
  Example of Fast DDS XML profiles that override the QoS table without a rebuild
  (docs/transport.md). Pass this file with the qos-profiles flag of any Tentacle executable,
  or set FASTRTPS_DEFAULT_PROFILES_FILE to its path.

  A data_writer / data_reader profile named after a topic replaces that topic's whole table entry
  in this process, so state every policy the topic relies on.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- Tighten the raw EMG deadline from the table's 20 ms to 4 ms, e.g. on a rig computer with a
         PREEMPT_RT kernel where tentacle-bench-wakeup shows the board's loop never late by more
         than 2 ms. Writer and reader must agree (reader deadline >= writer's). -->
    <data_writer profile_name="tentacle/emg/raw">
      <qos>
        <deadline><period><sec>0</sec><nanosec>4000000</nanosec></period></deadline>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>0</sec><nanosec>200000000</nanosec></lease_duration>
        </liveliness>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
      </topic>
    </data_writer>
    <data_reader profile_name="tentacle/emg/raw">
      <qos>
        <deadline><period><sec>0</sec><nanosec>4000000</nanosec></period></deadline>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration><sec>0</sec><nanosec>200000000</nanosec></lease_duration>
        </liveliness>
      </qos>
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
      </topic>
    </data_reader>
  </profiles>
</dds>
