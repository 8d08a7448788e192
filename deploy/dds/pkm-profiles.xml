<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS QoS profiles of pkm. Code picks a profile by name (topic + _writer/_reader,
     _lockstep for the lock-step simulation); QoS is changed here, not in code. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- UDP only, and no data-sharing on any endpoint (data_sharing OFF below). Fast DDS 2.9's
         shared-memory transport and data-sharing put process-shared mutexes in /dev/shm: a
         process killed while it holds one (kill -9, a crash) makes every peer that next takes
         it throw after 1 s ("Interprocess mutex timeout when locking"), uncaught on a Fast DDS
         thread, so the peer aborts. Measured here: the supervisor, and once the test
         process, died that way in 2 of 18 kill -9 test runs. Over UDP a dead peer is only
         silent. Lock-step throughput was also higher (3 200-3 250 against 2 880-3 080
         simulated cycles/s): the builtin transports send each sample over both. -->
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pkm_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
      <!-- UDP with unicast initial peers: an address without a port stands for the
           metatraffic ports of participant ids 0..31 (Fast DDS's default is 0..3). -->
      <transport_descriptor>
        <transport_id>pkm_udp_peers</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <!-- Participant lease 2 s (default 20 s) so that a killed process is unmatched quickly. -->
    <participant profile_name="pkm_participant" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>pkm_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>2</sec></leaseDuration>
            <leaseAnnouncement><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <!-- The participant of every process with DDS Security on (security DIR) unless another
         participant profile is named: pkm_participant with discovery over unicast
         only, to the participants of this host (initial peers 127.0.0.1, ids 0..31), and no
         metatraffic multicast. Fast DDS 2.9.1's SecurityManager fills one shared temporary
         proxy per participant when it matches a newly discovered participant's handshake
         endpoints, without a lock (fixed in 2.9.2, eProsima/Fast-DDS#3362 / #3373). With
         multicast discovery two receive threads (the multicast port's and the unicast port's)
         discover participants at once at start-up; when they collide one pair of participants
         never completes its PKI-DH handshake (the initiator resends its request every second,
         the other side drops it) and their endpoints never match: 1 secured stack start-up in
         4-5 failed here (supervisor in INIT, a command that never arrives). With unicast-only
         metatraffic every discovery and handshake message of a participant arrives on one port
         and one thread: 0 failures in 20 interleaved with 5 of 20 for multicast, same load.
         Across hosts, PKM_DDS_PEERS=IP;IP lists the other hosts as initial peers
         (deploy/security/README.md). -->
    <participant profile_name="pkm_participant_secured">
      <rtps>
        <userTransports><transport_id>pkm_udp_peers</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>2</sec></leaseDuration>
            <leaseAnnouncement><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList><locator><udpv4/></locator></metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
    <!-- pkm/joint_state: cyclic at 1 kHz; deadline = period + 2 ms (Fast DDS 2.9 reports misses up to ~1 ms early) -->
    <data_writer profile_name="joint_state_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><nanosec>3000000</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration><announcement_period><nanosec>50000000</nanosec></announcement_period></liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="joint_state_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><nanosec>3000000</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration></liveliness>
      </qos>
    </data_reader>
    <!-- pkm/joint_state in lock-step: no fixed rate, and no sample may be lost. Best effort with a
         keep-last 8 history: lock-step has one sample in flight per topic, which on one host
         (shared-memory transport) only a full port queue could drop. A lost sample would show
         as a late cycle (the gateway moves on after its lockstep_timeout); the lock-step tests
         require none. RELIABLE costs a quarter of the throughput (bench_stack, lock-step part:
         ~2 100 against ~2 900 cycles/s); use it for lock-step across hosts, where UDP drops. -->
    <data_writer profile_name="joint_state_lockstep_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration><announcement_period><nanosec>50000000</nanosec></announcement_period></liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="joint_state_lockstep_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration></liveliness>
      </qos>
    </data_reader>
    <!-- pkm/ee_state: cyclic at 1 kHz; deadline = period + 2 ms (Fast DDS 2.9 reports misses up to ~1 ms early) -->
    <data_writer profile_name="ee_state_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><nanosec>3000000</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration><announcement_period><nanosec>50000000</nanosec></announcement_period></liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="ee_state_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><nanosec>3000000</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration></liveliness>
      </qos>
    </data_reader>
    <!-- pkm/ee_state in lock-step: no fixed rate, and no sample may be lost. Best effort with a
         keep-last 8 history: lock-step has one sample in flight per topic, which on one host
         (shared-memory transport) only a full port queue could drop. A lost sample would show
         as a late cycle (the gateway moves on after its lockstep_timeout); the lock-step tests
         require none. RELIABLE costs a quarter of the throughput (bench_stack, lock-step part:
         ~2 100 against ~2 900 cycles/s); use it for lock-step across hosts, where UDP drops. -->
    <data_writer profile_name="ee_state_lockstep_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration><announcement_period><nanosec>50000000</nanosec></announcement_period></liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="ee_state_lockstep_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration></liveliness>
      </qos>
    </data_reader>
    <!-- pkm/drive_command: cyclic at 1 kHz; deadline = period + 2 ms (Fast DDS 2.9 reports misses up to ~1 ms early) -->
    <data_writer profile_name="drive_command_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><nanosec>3000000</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration><announcement_period><nanosec>50000000</nanosec></announcement_period></liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="drive_command_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <deadline><period><nanosec>3000000</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration></liveliness>
      </qos>
    </data_reader>
    <!-- pkm/drive_command in lock-step: no fixed rate, and no sample may be lost. Best effort with a
         keep-last 8 history: lock-step has one sample in flight per topic, which on one host
         (shared-memory transport) only a full port queue could drop. A lost sample would show
         as a late cycle (the gateway moves on after its lockstep_timeout); the lock-step tests
         require none. RELIABLE costs a quarter of the throughput (bench_stack, lock-step part:
         ~2 100 against ~2 900 cycles/s); use it for lock-step across hosts, where UDP drops. -->
    <data_writer profile_name="drive_command_lockstep_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration><announcement_period><nanosec>50000000</nanosec></announcement_period></liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="drive_command_lockstep_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration></liveliness>
      </qos>
    </data_reader>
    <!-- pkm/drive_status: on change + 10 Hz -->
    <data_writer profile_name="drive_status_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration><announcement_period><nanosec>50000000</nanosec></announcement_period></liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="drive_status_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration></liveliness>
      </qos>
    </data_reader>
    <!-- pkm/trajectory: on request -->
    <data_writer profile_name="trajectory_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
      <!-- 100 ms (default 3 s): a command line waits for its readers' acknowledgments before it
           exits, and a reader acknowledges on a heartbeat. -->
      <times><heartbeatPeriod><nanosec>100000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="trajectory_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
      </qos>
    </data_reader>
    <!-- pkm/supervisor_state: on change + 10 Hz heartbeat, deadline 500 ms -->
    <data_writer profile_name="supervisor_state_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <deadline><period><nanosec>500000000</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration><announcement_period><nanosec>50000000</nanosec></announcement_period></liveliness>
      </qos>
    </data_writer>
    <data_reader profile_name="supervisor_state_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <deadline><period><nanosec>500000000</nanosec></period></deadline>
        <liveliness><kind>AUTOMATIC</kind><lease_duration><nanosec>100000000</nanosec></lease_duration></liveliness>
      </qos>
    </data_reader>
    <!-- pkm/singularity: 100 Hz, monitors -->
    <data_writer profile_name="singularity_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="singularity_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
    <!-- pkm/operator_command: on request -->
    <data_writer profile_name="operator_command_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
      <!-- 100 ms (default 3 s): a command line waits for its readers' acknowledgments before it
           exits, and a reader acknowledges on a heartbeat. -->
      <times><heartbeatPeriod><nanosec>100000000</nanosec></heartbeatPeriod></times>
    </data_writer>
    <data_reader profile_name="operator_command_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
    <!-- pkm/controller_status: 100 Hz, monitors -->
    <data_writer profile_name="controller_status_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_writer>
    <data_reader profile_name="controller_status_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
    <!-- generic monitors (pkm echo / status) of any topic -->
    <data_writer profile_name="monitor_writer">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_writer>
    <!-- keep-last 64: pkm echo prints every sample, and one that is slower for a moment than
         a cyclic topic (1 kHz, or flat out in lock-step) catches up instead of losing some -->
    <data_reader profile_name="monitor_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
    <!-- pkm record, for every topic but the state topics (which it reads with their own
         reliable, transient-local reader): best-effort and no deadline, so it matches both the
         real-time and the lock-step writers; it takes each sample in the listener, the deep
         history only covers a moment when the listener is late -->
    <data_reader profile_name="recorder_reader">
      <topic><historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos></topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
      </qos>
    </data_reader>
    <!-- Fast DDS statistics DataWriters (option dds-statistics, PKM_DDS_STATISTICS=1): Fast DDS
         takes this profile by its name for every _fastdds_statistics_* writer. Its own default
         is pull mode (data only on a monitor's request after a heartbeat) with keep-last 10 per
         instance, and every writer -> reader pair is an instance: at 1 kHz a latency sample
         lives 10 ms, less than a heartbeat -> ACKNACK -> DATA round trip (5 + 5 ms response
         delays and the load), so the 1 kHz topics' latencies reached a monitor in some runs
         only (15 of 18 here). Keep-last 100 (100 ms at 1 kHz) and a heartbeat a second; still
         pull mode, so that a reliable monitor receives at most 100 samples per pair and
         heartbeat, and a stack without a monitor sends nothing (a best-effort monitor is sent
         every sample as it is written, pull mode or not). Up to 64 pairs per writer: Fast DDS's
         default of 10 instances drops every pair after the tenth for good (a pair is never
         disposed; every pkm command that writes operator_command or trajectory adds one to the
         supervisor's). A reliable monitor that matches late does not reach the 1 kHz pairs (see
         tests/interop/statistics_monitor.hpp). No data-sharing (see the transports). -->
    <data_writer profile_name="GENERIC_STATISTICS_PROFILE">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>100</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>6400</max_samples>
          <max_instances>64</max_instances>
          <max_samples_per_instance>100</max_samples_per_instance>
          <allocated_samples>100</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <data_sharing><kind>OFF</kind></data_sharing>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>ASYNCHRONOUS</kind></publishMode>
      </qos>
      <times><heartbeatPeriod><sec>1</sec></heartbeatPeriod></times>
      <propertiesPolicy>
        <properties>
          <property><name>fastdds.push_mode</name><value>false</value></property>
        </properties>
      </propertiesPolicy>
    </data_writer>
  </profiles>
</dds>
