<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for cairnd on the robot: one explicit network interface (edit `eth0` to the NIC that
     reaches the ground station; never let DDS pick interfaces on its own), and the tuning measured for
     multi-MB point clouds (dds.md §4, "cyc-tuned2"): 4000 B fragments in 65500 B messages, socket buffers
     of at least 4 MB (raise net.core.rmem_max / wmem_max to 4 MB or more, e.g. in
     /etc/sysctl.d/60-cairn-dds.conf), writer history high-water mark 8 MB and a 16 MB receive buffer.
     Discovery is by multicast (SPDP on 239.255.0.1): make sure the link and switches pass it, or list the
     station in <Discovery><Peers>. Select with the profile key dds.config_file. -->
<CycloneDDS xmlns="https://cdds.io/config" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="eth0"/>
      </Interfaces>
      <AllowMulticast>spdp</AllowMulticast>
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
