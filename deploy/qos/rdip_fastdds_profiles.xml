<?xml version="1.0" encoding="UTF-8"?>
<!-- Every QoS of rdip's training plane (Fast DDS 2.9, issue 4), by name. Services refer to these
     profiles by name only (libs/bus); docs/training_plane.md explains each choice.
     Participants:
       rdip_participant          one host: UDP on 127.0.0.1 only; discovery by multicast and
                                 unicast to the local ports.
       rdip_participant_network  several hosts: UDP on every interface; where multicast does not
                                 reach, combine with a discovery server (the discovery_server option)
                                 or, secured, with the other hosts' addresses (the peers option).
     No shared memory, in either: Fast DDS 2.9's shared-memory transport does not survive a
     process killed and restarted beside live ones. The restarted process reopens the dead one's
     port (same participant id, same port number) and recreates its segment, while the live
     processes may keep writing into the old, removed one: a replay buffer restarted after kill -9
     then heard nothing from workers or learner for good (seen twice in CI, PlaneE2E). UDP holds
     no state between processes; on loopback it ingests and trains at shared memory's rate
     (docs/benchmarks.md, training plane). Nothing is left in /dev/shm either.
     Endpoints (writer and reader of each topic share a name stem):
       transitions   reliable, volatile, KEEP_ALL: 4 samples per worker in the writer, 64 in the
                     reader. The buffer always takes what arrives; its rate limiter holds workers back
                     through insert_flow (a stats profile topic), not through full DDS histories: with
                     Fast DDS 2.9 a reader that refused samples for a full KEEP_ALL history left one
                     worker's writer blocked for good after the limiter had held it (measured).
       sample_request reliable, volatile, KEEP_LAST 64: credits learner -> buffer.
       sample_batch  reliable, volatile, KEEP_ALL bounded to 32 per learner: batches buffer -> learner.
       priority_update reliable, volatile, KEEP_LAST 64: TD errors learner -> buffer (prioritized
                     replay). KEEP_LAST, so the learner never blocks on it: a late or lost update
                     only leaves a priority older (the buffer restarted, or 64 behind).
       policy        reliable, TRANSIENT_LOCAL, KEEP_LAST 1 per chunk (keyed): a late worker
                     receives the latest weights.
       stats         reliable, TRANSIENT_LOCAL, KEEP_LAST 1 per key: metrics, statistics and
                     heartbeats; rdip monitor sees the latest value of every publisher at once.
     Reliable writers send heartbeats every 20 ms (Fast DDS's default is 3 s): a writer whose
     bounded history is full waits for acknowledgements, and with 3 s heartbeats a full
     sample_batch history stalled the learner for seconds (measured).
     Histories use DYNAMIC_REUSABLE memory: the types are bounded but large (a SampleBatch can
     reach 150 kB), so nothing is preallocated for their largest size. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>rdip_udp</transport_id>
        <type>UDPv4</type>
        <!-- --peers ADDRESS without a port (bus.h): the ports of participant ids 0..63 there. -->
        <maxInitialPeersRange>64</maxInitialPeersRange>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>rdip_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
        <!-- Discovery on one host is unicast to 127.0.0.1 (initialPeersList), to the ports of
             participant ids 0..N-1; the default N = 4 left participants with ids 5 and up unseen
             by newcomers (a monitor missed a worker): one host may run up to 64 participants. -->
        <maxInitialPeersRange>64</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="rdip_participant">
      <rtps>
        <userTransports>
          <transport_id>rdip_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <participantID>-1</participantID>
      </rtps>
    </participant>

    <participant profile_name="rdip_participant_network">
      <rtps>
        <userTransports>
          <transport_id>rdip_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <data_writer profile_name="transitions_writer">
      <topic><historyQos><kind>KEEP_ALL</kind></historyQos><resourceLimitsQos><max_samples>256</max_samples><max_instances>64</max_instances><max_samples_per_instance>4</max_samples_per_instance><allocated_samples>4</allocated_samples></resourceLimitsQos></topic>
      <qos><reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>200000000</nanosec></max_blocking_time></reliability><durability><kind>VOLATILE</kind></durability></qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="transitions_reader">
      <topic><historyQos><kind>KEEP_ALL</kind></historyQos><resourceLimitsQos><max_samples>4096</max_samples><max_instances>64</max_instances><max_samples_per_instance>64</max_samples_per_instance><allocated_samples>4</allocated_samples></resourceLimitsQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>VOLATILE</kind></durability></qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="sample_request_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability><durability><kind>VOLATILE</kind></durability></qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="sample_request_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>VOLATILE</kind></durability></qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="sample_batch_writer">
      <topic><historyQos><kind>KEEP_ALL</kind></historyQos><resourceLimitsQos><max_samples>4096</max_samples><max_instances>64</max_instances><max_samples_per_instance>32</max_samples_per_instance><allocated_samples>4</allocated_samples></resourceLimitsQos></topic>
      <qos><reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>200000000</nanosec></max_blocking_time></reliability><durability><kind>VOLATILE</kind></durability></qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="sample_batch_reader">
      <topic><historyQos><kind>KEEP_ALL</kind></historyQos><resourceLimitsQos><max_samples>4096</max_samples><max_instances>64</max_instances><max_samples_per_instance>32</max_samples_per_instance><allocated_samples>4</allocated_samples></resourceLimitsQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>VOLATILE</kind></durability></qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="priority_update_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time></reliability><durability><kind>VOLATILE</kind></durability></qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="priority_update_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>VOLATILE</kind></durability></qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="policy_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>500000000</nanosec></max_blocking_time></reliability><durability><kind>TRANSIENT_LOCAL</kind></durability></qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="policy_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>TRANSIENT_LOCAL</kind></durability></qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="stats_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>50000000</nanosec></max_blocking_time></reliability><durability><kind>TRANSIENT_LOCAL</kind></durability></qos>
      <times><heartbeatPeriod><sec>0</sec><nanosec>20000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="stats_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>TRANSIENT_LOCAL</kind></durability></qos>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
