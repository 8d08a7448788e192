<?xml version="1.0" encoding="UTF-8" ?>
<!-- The participant of pkm's Discovery Server (pkm-discovery-server passes it to Fast DDS's
     fast-discovery-server with -x). Only the lease differs from Fast DDS's defaults (20 s lease,
     3 s announcements); it is the stack's own (pkm-profiles.xml: 2 s, 0.5 s). A client drops a
     server that has been silent for its lease, and only a dropped server is met afresh: a
     server killed and restarted within its lease (same id, hence the same GUID) is taken by the
     clients for the old one. Measured on three hosts (tests/multihost, case ds-kill) with the
     default lease and a restart 6 s after kill -9: a newly started command line did not see
     the rig host for about 25 s after the restart; with a 4 s lease it saw it at once.
     pkm-discovery.service therefore restarts the server after more than this lease. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="pkm_discovery_server" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <!-- With -x the profile's protocol wins over the tool's own SERVER: say it. -->
            <discoveryProtocol>SERVER</discoveryProtocol>
            <leaseDuration><sec>2</sec></leaseDuration>
            <leaseAnnouncement><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
