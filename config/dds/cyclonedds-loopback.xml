<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for cairnd and cairn-station on one host: loopback only. Used by the tests (inside a
     network namespace with only lo, multicast on: tests/netns-run) and for a station on the robot itself.
     lo needs the MULTICAST flag (`ip link set lo multicast on` + a 224.0.0.0/4 route), or mixed-vendor
     discovery is slow and lossy (docs: ../../../shared/docs/dds.md pitfall 2). Large-sample tuning as in
     cyclonedds-robot.xml. Select with the profile key dds.config_file or CYCLONEDDS_URI=file://... -->
<CycloneDDS xmlns="https://cdds.io/config" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="true"/>
      </Interfaces>
      <AllowMulticast>true</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
      <FragmentSize>4000B</FragmentSize>
    </General>
    <Internal>
      <SocketReceiveBufferSize min="4MB"/>
      <SocketSendBufferSize min="4MB"/>
      <Watermarks>
        <WhcHigh>8MB</WhcHigh>
      </Watermarks>
    </Internal>
    <Sizing>
      <ReceiveBufferSize>16MB</ReceiveBufferSize>
    </Sizing>
    <Tracing>
      <Verbosity>warning</Verbosity>
      <OutputFile>stderr</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
