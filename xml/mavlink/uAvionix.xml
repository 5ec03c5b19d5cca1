<?xml version="1.0"?>
<mavlink>
  <!-- uAvionix contact info:                                     -->
  <!-- company URL: http://www.uAvionix.com                       -->
  <!-- email contact: matt@uAvionix.com or jeff@uAvionix.com      -->
  <!-- mavlink ID range: 10000 - 10099                            -->
  <include>common.xml</include>
  <enums>
    <enum name="UAVIONIX_ADSB_OUT_DYNAMIC_STATE" bitmask="true">
      <description>State flags for ADS-B transponder dynamic report</description>
      <entry value="1" name="UAVIONIX_ADSB_OUT_DYNAMIC_STATE_INTENT_CHANGE"/>
      <entry value="2" name="UAVIONIX_ADSB_OUT_DYNAMIC_STATE_AUTOPILOT_ENABLED"/>
      <entry value="4" name="UAVIONIX_ADSB_OUT_DYNAMIC_STATE_NICBARO_CROSSCHECKED"/>
      <entry value="8" name="UAVIONIX_ADSB_OUT_DYNAMIC_STATE_ON_GROUND"/>
      <entry value="16" name="UAVIONIX_ADSB_OUT_DYNAMIC_STATE_IDENT"/>
    </enum>
    <enum name="UAVIONIX_ADSB_OUT_RF_SELECT" bitmask="true">
      <description>Transceiver RF control flags for ADS-B transponder dynamic reports</description>
      <entry value="1" name="UAVIONIX_ADSB_OUT_RF_SELECT_RX_ENABLED"/>
      <entry value="2" name="UAVIONIX_ADSB_OUT_RF_SELECT_TX_ENABLED"/>
    </enum>
    <enum name="UAVIONIX_ADSB_OUT_DYNAMIC_GPS_FIX">
      <description>Status for ADS-B transponder dynamic input</description>
      <entry value="0" name="UAVIONIX_ADSB_OUT_DYNAMIC_GPS_FIX_NONE_0"/>
      <entry value="1" name="UAVIONIX_ADSB_OUT_DYNAMIC_GPS_FIX_NONE_1"/>
      <entry value="2" name="UAVIONIX_ADSB_OUT_DYNAMIC_GPS_FIX_2D"/>
      <entry value="3" name="UAVIONIX_ADSB_OUT_DYNAMIC_GPS_FIX_3D"/>
      <entry value="4" name="UAVIONIX_ADSB_OUT_DYNAMIC_GPS_FIX_DGPS"/>
      <entry value="5" name="UAVIONIX_ADSB_OUT_DYNAMIC_GPS_FIX_RTK"/>
    </enum>
    <enum name="UAVIONIX_ADSB_RF_HEALTH" bitmask="true">
      <description>Status flags for ADS-B transponder dynamic output</description>
      <entry value="1" name="UAVIONIX_ADSB_RF_HEALTH_OK"/>
      <entry value="2" name="UAVIONIX_ADSB_RF_HEALTH_FAIL_TX"/>
      <entry value="16" name="UAVIONIX_ADSB_RF_HEALTH_FAIL_RX"/>
    </enum>
    <enum name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE">
      <description>Definitions for aircraft size</description>
      <entry value="0" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_NO_DATA"/>
      <entry value="1" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L15M_W23M"/>
      <entry value="2" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L25M_W28P5M"/>
      <entry value="3" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L25_34M"/>
      <entry value="4" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L35_33M"/>
      <entry value="5" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L35_38M"/>
      <entry value="6" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L45_39P5M"/>
      <entry value="7" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L45_45M"/>
      <entry value="8" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L55_45M"/>
      <entry value="9" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L55_52M"/>
      <entry value="10" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L65_59P5M"/>
      <entry value="11" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L65_67M"/>
      <entry value="12" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L75_W72P5M"/>
      <entry value="13" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L75_W80M"/>
      <entry value="14" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L85_W80M"/>
      <entry value="15" name="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE_L85_W90M"/>
    </enum>
    <enum name="UAVIONIX_ADSB_OUT_CFG_GPS_OFFSET_LAT">
      <description>GPS lataral offset encoding</description>
      <entry value="0" name="UAVIONIX_ADSB_OUT_CFG_GPS_OFFSET_LAT_NO_DATA"/>
      <entry value="1" name="UAVIONIX_ADSB_OUT_CFG_GPS_OFFSET_LAT_LEFT_2M"/>
      <entry value="2" name="UAVIONIX_ADSB_OUT_CFG_GPS_OFFSET_LAT_LEFT_4M"/>
      <entry value="3" name="UAVIONIX_ADSB_OUT_CFG_GPS_OFFSET_LAT_LEFT_6M"/>
      <entry value="4" name="UAVIONIX_ADSB_OUT_CFG_GPS_OFFSET_LAT_RIGHT_0M"/>
      <entry value="5" name="UAVIONIX_ADSB_OUT_CFG_GPS_OFFSET_LAT_RIGHT_2M"/>
      <entry value="6" name="UAVIONIX_ADSB_OUT_CFG_GPS_OFFSET_LAT_RIGHT_4M"/>
      <entry value="7" name="UAVIONIX_ADSB_OUT_CFG_GPS_OFFSET_LAT_RIGHT_6M"/>
    </enum>
    <enum name="UAVIONIX_ADSB_OUT_CFG_GPS_OFFSET_LON">
      <description>GPS longitudinal offset encoding</description>
      <entry value="0" name="UAVIONIX_ADSB_OUT_CFG_GPS_OFFSET_LON_NO_DATA"/>
      <entry value="1" name="UAVIONIX_ADSB_OUT_CFG_GPS_OFFSET_LON_APPLIED_BY_SENSOR"/>
    </enum>
    <enum name="UAVIONIX_ADSB_EMERGENCY_STATUS">
      <description>Emergency status encoding</description>
      <entry value="0" name="UAVIONIX_ADSB_OUT_NO_EMERGENCY"/>
      <entry value="1" name="UAVIONIX_ADSB_OUT_GENERAL_EMERGENCY"/>
      <entry value="2" name="UAVIONIX_ADSB_OUT_LIFEGUARD_EMERGENCY"/>
      <entry value="3" name="UAVIONIX_ADSB_OUT_MINIMUM_FUEL_EMERGENCY"/>
      <entry value="4" name="UAVIONIX_ADSB_OUT_NO_COMM_EMERGENCY"/>
      <entry value="5" name="UAVIONIX_ADSB_OUT_UNLAWFUL_INTERFERANCE_EMERGENCY"/>
      <entry value="6" name="UAVIONIX_ADSB_OUT_DOWNED_AIRCRAFT_EMERGENCY"/>
      <entry value="7" name="UAVIONIX_ADSB_OUT_RESERVED"/>
    </enum>
    <enum name="UAVIONIX_ADSB_OUT_CONTROL_STATE" bitmask="true">
      <description>State flags for ADS-B transponder dynamic report</description>
      <entry value="1" name="UAVIONIX_ADSB_OUT_CONTROL_STATE_EXTERNAL_BARO_CROSSCHECKED"/>
      <entry value="4" name="UAVIONIX_ADSB_OUT_CONTROL_STATE_ON_GROUND"/>
      <entry value="8" name="UAVIONIX_ADSB_OUT_CONTROL_STATE_IDENT_BUTTON_ACTIVE"/>
      <entry value="16" name="UAVIONIX_ADSB_OUT_CONTROL_STATE_MODE_A_ENABLED"/>
      <entry value="32" name="UAVIONIX_ADSB_OUT_CONTROL_STATE_MODE_C_ENABLED"/>
      <entry value="64" name="UAVIONIX_ADSB_OUT_CONTROL_STATE_MODE_S_ENABLED"/>
      <entry value="128" name="UAVIONIX_ADSB_OUT_CONTROL_STATE_1090ES_TX_ENABLED"/>
    </enum>
    <enum name="UAVIONIX_ADSB_XBIT" bitmask="true">
      <description>State flags for X-Bit and reserved fields.</description>
      <entry value="128" name="UAVIONIX_ADSB_XBIT_ENABLED"/>
    </enum>
    <enum name="UAVIONIX_ADSB_OUT_STATUS_STATE" bitmask="true">
      <description>State flags for ADS-B transponder status report</description>
      <entry value="1" name="UAVIONIX_ADSB_OUT_STATUS_STATE_ON_GROUND"/>
      <entry value="2" name="UAVIONIX_ADSB_OUT_STATUS_STATE_INTERROGATED_SINCE_LAST"/>
      <entry value="4" name="UAVIONIX_ADSB_OUT_STATUS_STATE_XBIT_ENABLED"/>
      <entry value="8" name="UAVIONIX_ADSB_OUT_STATUS_STATE_IDENT_ACTIVE"/>
      <entry value="16" name="UAVIONIX_ADSB_OUT_STATUS_STATE_MODE_A_ENABLED"/>
      <entry value="32" name="UAVIONIX_ADSB_OUT_STATUS_STATE_MODE_C_ENABLED"/>
      <entry value="64" name="UAVIONIX_ADSB_OUT_STATUS_STATE_MODE_S_ENABLED"/>
      <entry value="128" name="UAVIONIX_ADSB_OUT_STATUS_STATE_1090ES_TX_ENABLED"/>
    </enum>
    <enum name="UAVIONIX_ADSB_OUT_STATUS_NIC_NACP">
      <description>State flags for ADS-B transponder status report</description>
      <entry value="1" name="UAVIONIX_ADSB_NIC_CR_20_NM"/>
      <entry value="2" name="UAVIONIX_ADSB_NIC_CR_8_NM"/>
      <entry value="3" name="UAVIONIX_ADSB_NIC_CR_4_NM"/>
      <entry value="4" name="UAVIONIX_ADSB_NIC_CR_2_NM"/>
      <entry value="5" name="UAVIONIX_ADSB_NIC_CR_1_NM"/>
      <entry value="6" name="UAVIONIX_ADSB_NIC_CR_0_3_NM"/>
      <entry value="7" name="UAVIONIX_ADSB_NIC_CR_0_2_NM"/>
      <entry value="8" name="UAVIONIX_ADSB_NIC_CR_0_1_NM"/>
      <entry value="9" name="UAVIONIX_ADSB_NIC_CR_75_M"/>
      <entry value="10" name="UAVIONIX_ADSB_NIC_CR_25_M"/>
      <entry value="11" name="UAVIONIX_ADSB_NIC_CR_7_5_M"/>
      <entry value="16" name="UAVIONIX_ADSB_NACP_EPU_10_NM"/>
      <entry value="32" name="UAVIONIX_ADSB_NACP_EPU_4_NM"/>
      <entry value="48" name="UAVIONIX_ADSB_NACP_EPU_2_NM"/>
      <entry value="64" name="UAVIONIX_ADSB_NACP_EPU_1_NM"/>
      <entry value="80" name="UAVIONIX_ADSB_NACP_EPU_0_5_NM"/>
      <entry value="96" name="UAVIONIX_ADSB_NACP_EPU_0_3_NM"/>
      <entry value="112" name="UAVIONIX_ADSB_NACP_EPU_0_1_NM"/>
      <entry value="128" name="UAVIONIX_ADSB_NACP_EPU_0_05_NM"/>
      <entry value="144" name="UAVIONIX_ADSB_NACP_EPU_30_M"/>
      <entry value="160" name="UAVIONIX_ADSB_NACP_EPU_10_M"/>
      <entry value="176" name="UAVIONIX_ADSB_NACP_EPU_3_M"/>
    </enum>
    <enum name="UAVIONIX_ADSB_OUT_STATUS_FAULT" bitmask="true">
      <description>State flags for ADS-B transponder fault report</description>
      <entry value="8" name="UAVIONIX_ADSB_OUT_STATUS_FAULT_STATUS_MESSAGE_UNAVAIL"/>
      <entry value="16" name="UAVIONIX_ADSB_OUT_STATUS_FAULT_GPS_NO_POS"/>
      <entry value="32" name="UAVIONIX_ADSB_OUT_STATUS_FAULT_GPS_UNAVAIL"/>
      <entry value="64" name="UAVIONIX_ADSB_OUT_STATUS_FAULT_TX_SYSTEM_FAIL"/>
      <entry value="128" name="UAVIONIX_ADSB_OUT_STATUS_FAULT_MAINT_REQ"/>
    </enum>
  </enums>
  <messages>
    <message id="10001" name="UAVIONIX_ADSB_OUT_CFG">
      <description>Static data to configure the ADS-B transponder (send within 10 sec of a POR and every 10 sec thereafter)</description>
      <field type="uint32_t" name="ICAO">Vehicle address (24 bit)</field>
      <field type="char[9]" name="callsign">Vehicle identifier (8 characters, null terminated, valid characters are A-Z, 0-9, " " only)</field>
      <field type="uint8_t" name="emitterType" enum="ADSB_EMITTER_TYPE">Transmitting vehicle type. See ADSB_EMITTER_TYPE enum</field>
      <field type="uint8_t" name="aircraftSize" enum="UAVIONIX_ADSB_OUT_CFG_AIRCRAFT_SIZE">Aircraft length and width encoding (table 2-35 of DO-282B)</field>
      <field type="uint8_t" name="gpsOffsetLat" enum="UAVIONIX_ADSB_OUT_CFG_GPS_OFFSET_LAT">GPS antenna lateral offset (table 2-36 of DO-282B)</field>
      <field type="uint8_t" name="gpsOffsetLon" enum="UAVIONIX_ADSB_OUT_CFG_GPS_OFFSET_LON">GPS antenna longitudinal offset from nose [if non-zero, take position (in meters) divide by 2 and add one] (table 2-37 DO-282B)</field>
      <field type="uint16_t" name="stallSpeed" units="cm/s">Aircraft stall speed in cm/s</field>
      <field type="uint8_t" name="rfSelect" enum="UAVIONIX_ADSB_OUT_RF_SELECT">ADS-B transponder receiver and transmit enable flags</field>
    </message>
    <message id="10002" name="UAVIONIX_ADSB_OUT_DYNAMIC">
      <description>Dynamic data used to generate ADS-B out transponder data (send at 5Hz)</description>
      <field type="uint32_t" name="utcTime" units="s">UTC time in seconds since GPS epoch (Jan 6, 1980). If unknown set to UINT32_MAX</field>
      <field type="int32_t" name="gpsLat" units="degE7">Latitude WGS84 (deg * 1E7). If unknown set to INT32_MAX</field>
      <field type="int32_t" name="gpsLon" units="degE7">Longitude WGS84 (deg * 1E7). If unknown set to INT32_MAX</field>
      <field type="int32_t" name="gpsAlt" units="mm">Altitude (WGS84). UP +ve. If unknown set to INT32_MAX</field>
      <field type="uint8_t" name="gpsFix" enum="UAVIONIX_ADSB_OUT_DYNAMIC_GPS_FIX">0-1: no fix, 2: 2D fix, 3: 3D fix, 4: DGPS, 5: RTK</field>
      <field type="uint8_t" name="numSats">Number of satellites visible. If unknown set to UINT8_MAX</field>
      <field type="int32_t" name="baroAltMSL" units="mbar">Barometric pressure altitude (MSL) relative to a standard atmosphere of 1013.2 mBar and NOT bar corrected altitude (m * 1E-3). (up +ve). If unknown set to INT32_MAX</field>
      <field type="uint32_t" name="accuracyHor" units="mm">Horizontal accuracy in mm (m * 1E-3). If unknown set to UINT32_MAX</field>
      <field type="uint16_t" name="accuracyVert" units="cm">Vertical accuracy in cm. If unknown set to UINT16_MAX</field>
      <field type="uint16_t" name="accuracyVel" units="mm/s">Velocity accuracy in mm/s (m * 1E-3). If unknown set to UINT16_MAX</field>
      <field type="int16_t" name="velVert" units="cm/s">GPS vertical speed in cm/s. If unknown set to INT16_MAX</field>
      <field type="int16_t" name="velNS" units="cm/s">North-South velocity over ground in cm/s North +ve. If unknown set to INT16_MAX</field>
      <field type="int16_t" name="VelEW" units="cm/s">East-West velocity over ground in cm/s East +ve. If unknown set to INT16_MAX</field>
      <field type="uint8_t" name="emergencyStatus" enum="UAVIONIX_ADSB_EMERGENCY_STATUS">Emergency status</field>
      <field type="uint16_t" name="state" enum="UAVIONIX_ADSB_OUT_DYNAMIC_STATE">ADS-B transponder dynamic input state flags</field>
      <field type="uint16_t" name="squawk">Mode A code (typically 1200 [0x04B0] for VFR)</field>
    </message>
    <message id="10003" name="UAVIONIX_ADSB_TRANSCEIVER_HEALTH_REPORT">
      <description>Transceiver heartbeat with health report (updated every 10s)</description>
      <field type="uint8_t" name="rfHealth" enum="UAVIONIX_ADSB_RF_HEALTH">ADS-B transponder messages</field>
    </message>
    <message id="10004" name="UAVIONIX_ADSB_OUT_CFG_REGISTRATION">
      <description>Aircraft Registration.</description>
      <field type="char[9]" name="registration">Aircraft Registration (ASCII string A-Z, 0-9 only), e.g. "N8644B ". Trailing spaces (0x20) only. This is null-terminated.</field>
    </message>
    <message id="10005" name="UAVIONIX_ADSB_OUT_CFG_FLIGHTID">
      <description>Flight Identification for ADSB-Out vehicles.</description>
      <field type="char[9]" name="flight_id">Flight Identification: 8 ASCII characters, '0' through '9', 'A' through 'Z' or space. Spaces (0x20) used as a trailing pad character, or when call sign is unavailable. Reflects Control message setting. This is null-terminated.</field>
    </message>
    <message id="10006" name="UAVIONIX_ADSB_GET">
      <description>Request messages.</description>
      <field type="uint32_t" name="ReqMessageId">Message ID to request. Supports any message in this 10000-10099 range</field>
    </message>
    <message id="10007" name="UAVIONIX_ADSB_OUT_CONTROL">
      <description>Control message with all data sent in UCP control message.</description>
      <field type="uint8_t" name="state" enum="UAVIONIX_ADSB_OUT_CONTROL_STATE">ADS-B transponder control state flags</field>
      <field type="int32_t" name="baroAltMSL" units="mbar">Barometric pressure altitude (MSL) relative to a standard atmosphere of 1013.2 mBar and NOT bar corrected altitude (m * 1E-3). (up +ve). If unknown set to INT32_MAX</field>
      <field type="uint16_t" name="squawk">Mode A code (typically 1200 [0x04B0] for VFR)</field>
      <field type="uint8_t" name="emergencyStatus" enum="UAVIONIX_ADSB_EMERGENCY_STATUS">Emergency status</field>
      <field type="char[8]" name="flight_id">Flight Identification: 8 ASCII characters, '0' through '9', 'A' through 'Z' or space. Spaces (0x20) used as a trailing pad character, or when call sign is unavailable.</field>
      <field type="uint8_t" name="x_bit" enum="UAVIONIX_ADSB_XBIT">X-Bit enable (military transponders only)</field>
    </message>
    <message id="10008" name="UAVIONIX_ADSB_OUT_STATUS">
      <description>Status message with information from UCP Heartbeat and Status messages.</description>
      <field type="uint8_t" name="state" enum="UAVIONIX_ADSB_OUT_STATUS_STATE">ADS-B transponder status state flags</field>
      <field type="uint16_t" name="squawk">Mode A code (typically 1200 [0x04B0] for VFR)</field>
      <field type="uint8_t" name="NIC_NACp" enum="UAVIONIX_ADSB_OUT_STATUS_NIC_NACP">Integrity and Accuracy of traffic reported as a 4-bit value for each field (NACp 7:4, NIC 3:0) and encoded by Containment Radius (HPL) and Estimated Position Uncertainty (HFOM), respectively</field>
      <field type="uint8_t" name="boardTemp">Board temperature in C</field>
      <field type="uint8_t" name="fault" enum="UAVIONIX_ADSB_OUT_STATUS_FAULT">ADS-B transponder fault flags</field>
      <field type="char[8]" name="flight_id">Flight Identification: 8 ASCII characters, '0' through '9', 'A' through 'Z' or space. Spaces (0x20) used as a trailing pad character, or when call sign is unavailable.</field>
    </message>
  </messages>
</mavlink>
