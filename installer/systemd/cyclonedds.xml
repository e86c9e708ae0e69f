<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS configuration of vgt-runtime on a site network (docs/distributed.md).
  The service reads it through CYCLONEDDS_URI=file:///etc/vgt/cyclonedds.xml; give the
  consoles the same file, with their own interface.

  One interface, no multicast, discovery by unicast to the hosts listed under Peers: the
  runtime and its consoles find each other only where they are told to, and nothing on the
  plant network is flooded with discovery traffic.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <!-- The interface on the network the consoles are on. -->
        <NetworkInterface name="eth0"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <!-- Unicast discovery sends to the ports of participant indices 0..max on every
           peer: the maximum must exceed the DDS participants one host runs. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <!-- Every console host, and this host for local tools. -->
        <Peer address="127.0.0.1"/>
        <Peer address="192.0.2.10"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
