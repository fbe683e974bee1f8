<?xml version="1.0" encoding="UTF-8"?>
<!--
  transport_multiprocess_test: tentacle/emg/raw under a 2 ms deadline (the table has 20 ms), so a
  100 ms pause is 50 missed periods, and the XML override is exercised across processes.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="tentacle/emg/raw">
      <qos>
        <deadline><period><sec>0</sec><nanosec>2000000</nanosec></period></deadline>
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
        <deadline><period><sec>0</sec><nanosec>2000000</nanosec></period></deadline>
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
