<?xml version="1.0"?>
<!-- auvnav MAVLink dialect.
     Sensors and ground stations speak standard messages (ardupilotmega + development, which
     brings RANGING_BEACON id 513). The only private message is the bridge's drop/reject counters:
     no standard message carries per-reason link statistics of a companion process.
     Private ids 59000-59099 are unallocated. Generated for Rust by mavlink-bindgen
     (mavlink-bridge/dialect/build.rs) and for Python by pymavlink's mavgen (tests/python). -->
<mavlink>
  <include>ardupilotmega.xml</include>
  <include>development.xml</include>
  <version>3</version>
  <dialect>0</dialect>
  <messages>
    <message id="59000" name="AUVNAV_BRIDGE_STATS">
      <description>Counters of the auvnav bridge since start: what arrived, what was dropped at the link layer and why, and what the navigator fused or rejected. Sent at the stats rate (default 1 Hz).</description>
      <field type="uint32_t" name="time_boot_ms" units="ms">Bridge time since start.</field>
      <field type="uint32_t" name="frames_ok">CRC-valid frames received (any message id).</field>
      <field type="uint32_t" name="bad_crc">Frames dropped for a bad checksum.</field>
      <field type="uint32_t" name="unknown_id">CRC-unknown message ids dropped (id not in the dialect).</field>
      <field type="uint32_t" name="parse_error">CRC-valid frames whose payload did not decode (e.g. invalid enum value).</field>
      <field type="uint32_t" name="unsigned_dropped">Frames dropped because signing is required and the frame was not signed (MAVLink 1, or MAVLink 2 without a signature).</field>
      <field type="uint32_t" name="garbage_bytes">Bytes skipped while looking for a frame start.</field>
      <field type="uint32_t" name="measurements">Measurements decoded from sensor messages and pushed to the navigator.</field>
      <field type="uint32_t" name="fused">Measurements the navigator accepted.</field>
      <field type="uint32_t" name="rejected_decode">Sensor messages rejected by the decoder or the clock (NaN, unknown beacon, past timestamp, depth above surface, ...); duplicates are counted apart.</field>
      <field type="uint32_t" name="rejected_nav">Measurements the navigator rejected.</field>
      <field type="uint32_t" name="tx_frames">Frames sent on all links.</field>
      <field type="uint32_t" name="tx_errors">Sends that failed (peer absent, buffer full); the frame is dropped, nothing else is.</field>
      <extensions/>
      <field type="uint32_t" name="bad_signature">Signed frames whose signature does not verify (another key, or altered).</field>
      <field type="uint32_t" name="replayed">Signed frames whose signing timestamp is not newer than the stream's last accepted one (replays).</field>
      <field type="uint32_t" name="kernel_drops">Datagrams the kernel dropped because a UDP socket's receive buffer was full.</field>
      <field type="uint32_t" name="truncated">Frame candidates cut off by the end of a datagram or stream.</field>
      <field type="uint32_t" name="duplicates">Sensor messages dropped as duplicates (same stream, same timestamp: two routes), never fused twice.</field>
      <field type="uint32_t" name="restarts">Navigator restarts after a sensor gap longer than timing.max_predict_s.</field>
    </message>
  </messages>
</mavlink>
