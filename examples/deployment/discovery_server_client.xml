<?xml version="1.0" encoding="UTF-8" ?>
<!--
  edgestamp nodes as clients of a Fast DDS discovery server (Fast DDS 2.9), instead of
  discovery by unicast initial peers (dds.transport: udp, dds.peers). Every node only needs
  the server's address; data still flows directly between the nodes.

  The server, on the machine with 10.77.0.2 (fastdds-tools; -i 0 gives the GUID prefix below):
      fastdds discovery -i 0 -l 10.77.0.2 -p 11811

  Every node's configuration:
      dds: {domain_id: 42, transport: xml, profiles_file: examples/deployment/discovery_server_client.xml}

  The same file works on every node: nothing in it names the node's own address. Change the
  server's address (and port) below to yours. Details: docs/deployment.md.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- UDP only: with Fast DDS's built-in transports, nodes that share /dev/shm and a host
           id (network namespaces on one machine, containers) would talk over shared memory
           instead, and a whitelist would go here to pin a multi-homed node to one network. -->
      <transport_descriptor>
        <transport_id>edgestamp_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <!-- is_default_profile: edgestamp creates its participants with the default profile. -->
    <participant profile_name="edgestamp_discovery_client" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>edgestamp_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <!-- The prefix `fastdds discovery -i 0` uses: 44.53.<id in hex>.5f.45.50.52.4f.53.49.4d.41 -->
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>10.77.0.2</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
