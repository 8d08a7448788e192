<?xml version="1.0" encoding="UTF-8"?>
<!-- For tests that put two participants in one process (test_gateway_node): samples between
     them go through the transports, as between two processes. Fast DDS 2.9's intra-process
     path can deadlock at teardown (a reader deleted while the other participant's liveliness
     assertion is delivered to it intra-process; seen here once in three runs). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <library_settings>
    <intraprocess_delivery>OFF</intraprocess_delivery>
  </library_settings>
</dds>
