<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on loopback only (tests, and all processes of one host). Multicast stays on so that
     Fast DDS participants bound to 127.0.0.1 discover it too (../shared/notes/dds.md).
     Use: CYCLONEDDS_URI=file://$PWD/deploy/cyclone/loopback.xml -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1" multicast="true"/>
      </Interfaces>
      <AllowMulticast>true</AllowMulticast>
    </General>
    <Tracing><Verbosity>warning</Verbosity><OutputFile>stderr</OutputFile></Tracing>
  </Domain>
</CycloneDDS>
