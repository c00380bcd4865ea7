<?xml version="1.0" encoding="UTF-8" ?>
<!--
  canyon's default transport for Fast DDS 2.9 (docs/dds.md): traffic stays on this host.

  - shared memory between the processes of the host (Fast DDS's SHM transport);
  - UDPv4 bound to 127.0.0.1 only (interfaceWhiteList), for discovery and for data that shared
    memory cannot carry;
  - discovery by unicast: the participant's metatraffic unicast locator is 127.0.0.1 (port 0:
    Fast DDS puts the well-known port of the domain and participant id there), it has no
    metatraffic multicast locator, and its initial peers are 127.0.0.1 at the well-known ports of
    participant ids 0..31 (maxInitialPeersRange). Nothing is sent to a multicast group or on
    another interface.

  The domain id is not in the file: the program gives it when it creates the participant.
  canyon::dds::MakeParticipantQos(TransportMode::kLoopback) builds the same configuration in
  code. Other Fast DDS programs (and ROS 2 with rmw_fastrtps) can use this file with
  FASTRTPS_DEFAULT_PROFILES_FILE=<path> (the profile is the default one).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>canyon_shm</transport_id>
        <type>SHM</type>
        <!-- 8 MiB and 8192 messages: Fast DDS's 512 kB and 512 drop samples of bursts of
             thousands (canyon::dds::kShmSegmentBytes, kShmPortQueueMessages) -->
        <segment_size>8388608</segment_size>
        <port_queue_capacity>8192</port_queue_capacity>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>canyon_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="canyon_loopback" is_default_profile="true">
      <rtps>
        <name>canyon</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>canyon_shm</transport_id>
          <transport_id>canyon_udp_loopback</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>6</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
