<?xml version="1.0"?>
<mavlink>
  <include>common.xml</include>
  <!-- Vendors -->
  <include>uAvionix.xml</include>
  <include>icarous.xml</include>
  <include>loweheiser.xml</include>
  <include>cubepilot.xml</include>
  <include>csAirLink.xml</include>
  <dialect>2</dialect>
  <!-- Note that ArduPilot-specific messages should use the command id range from 150 to 250, to leave plenty of room for growth of common.xml If you prototype a message here, then you should consider if it is general enough to move into common.xml later -->
  <enums>
    <enum name="ACCELCAL_VEHICLE_POS">
      <entry value="1" name="ACCELCAL_VEHICLE_POS_LEVEL"/>
      <entry value="2" name="ACCELCAL_VEHICLE_POS_LEFT"/>
      <entry value="3" name="ACCELCAL_VEHICLE_POS_RIGHT"/>
      <entry value="4" name="ACCELCAL_VEHICLE_POS_NOSEDOWN"/>
      <entry value="5" name="ACCELCAL_VEHICLE_POS_NOSEUP"/>
      <entry value="6" name="ACCELCAL_VEHICLE_POS_BACK"/>
      <entry value="16777215" name="ACCELCAL_VEHICLE_POS_SUCCESS"/>
      <entry value="16777216" name="ACCELCAL_VEHICLE_POS_FAILED"/>
    </enum>
    <!-- HEADING_TYPE moved to common.xml -->
    <!-- ardupilot specific MAV_CMD_* commands -->
    <enum name="MAV_CMD">
      <!-- 200 to 214 used by common.xml -->
      <entry value="215" name="MAV_CMD_DO_SET_RESUME_REPEAT_DIST" hasLocation="false" isDestination="false">
        <description>Set the distance to be repeated on mission resume</description>
        <param index="1" label="Distance" units="m">Distance.</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="216" name="MAV_CMD_DO_SPRAYER" hasLocation="false" isDestination="false">
        <description>Control attached liquid sprayer</description>
        <param index="1" label="Sprayer Enable" minValue="0" maxValue="1" increment="1">0: disable sprayer. 1: enable sprayer.</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="217" name="MAV_CMD_DO_SEND_SCRIPT_MESSAGE" hasLocation="false" isDestination="false">
        <description>Pass instructions onto scripting, a script should be checking for a new command</description>
        <param index="1" label="ID" minValue="0" maxValue="65535" increment="1">uint16 ID value to be passed to scripting</param>
        <param index="2" label="param 1">float value to be passed to scripting</param>
        <param index="3" label="param 2">float value to be passed to scripting</param>
        <param index="4" label="param 3">float value to be passed to scripting</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="218" name="MAV_CMD_DO_AUX_FUNCTION">
        <description>Execute auxiliary function</description>
        <param index="1" label="AuxiliaryFunction">Auxiliary Function.</param>
        <param index="2" label="SwitchPosition" enum="MAV_CMD_DO_AUX_FUNCTION_SWITCH_LEVEL">Switch Level.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="83" name="MAV_CMD_NAV_ALTITUDE_WAIT" hasLocation="false" isDestination="false">
        <description>Mission command to wait for an altitude or downwards vertical speed. This is meant for high altitude balloon launches, allowing the aircraft to be idle until either an altitude is reached or a negative vertical speed is reached (indicating early balloon burst). The wiggle time is how often to wiggle the control surfaces to prevent them seizing up.</description>
        <param index="1" label="Altitude" units="m">Altitude.</param>
        <param index="2" label="Descent Speed" units="m/s">Descent speed.</param>
        <param index="3" label="Wiggle Time" units="s">How long to wiggle the control surfaces to prevent them seizing up.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42000" name="MAV_CMD_POWER_OFF_INITIATED" hasLocation="false" isDestination="false">
        <description>A system wide power-off event has been initiated.</description>
        <param index="1">Empty.</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <!-- MAV_CMD_SOLO_BTN_* are here to provide vendor-specific support for 3DR Solo until a better solution is found to atomically make multiple commands with control flow -->
      <entry value="42001" name="MAV_CMD_SOLO_BTN_FLY_CLICK" hasLocation="false" isDestination="false">
        <description>FLY button has been clicked.</description>
        <param index="1">Empty.</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42002" name="MAV_CMD_SOLO_BTN_FLY_HOLD" hasLocation="false" isDestination="false">
        <description>FLY button has been held for 1.5 seconds.</description>
        <param index="1" label="Takeoff Altitude" units="m">Takeoff altitude.</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42003" name="MAV_CMD_SOLO_BTN_PAUSE_CLICK" hasLocation="false" isDestination="false">
        <description>PAUSE button has been clicked.</description>
        <param index="1" label="Shot Mode" minValue="0" maxValue="1" increment="1">1 if Solo is in a shot mode, 0 otherwise.</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42004" name="MAV_CMD_FIXED_MAG_CAL" hasLocation="false" isDestination="false">
        <description>Magnetometer calibration based on fixed position
        in earth field given by inclination, declination and intensity.</description>
        <param index="1" label="Declination" units="deg">Magnetic declination.</param>
        <param index="2" label="Inclination" units="deg">Magnetic inclination.</param>
        <param index="3" label="Intensity" units="mgauss">Magnetic intensity.</param>
        <param index="4" label="Yaw" units="deg">Yaw.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42005" name="MAV_CMD_FIXED_MAG_CAL_FIELD" hasLocation="false" isDestination="false">
        <description>Magnetometer calibration based on fixed expected field values.</description>
        <param index="1" label="Field X" units="mgauss">Field strength X.</param>
        <param index="2" label="Field Y" units="mgauss">Field strength Y.</param>
        <param index="3" label="Field Z" units="mgauss">Field strength Z.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <!-- 42006 MAV_CMD_FIXED_MAG_CAL_YAW moved to common.xml -->
      <entry value="42007" name="MAV_CMD_SET_EKF_SOURCE_SET" hasLocation="false" isDestination="false">
        <description>Set EKF sensor source set.</description>
        <param index="1" label="SourceSetId" minValue="1" maxValue="3" increment="1">Source Set Id.</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42424" name="MAV_CMD_DO_START_MAG_CAL" hasLocation="false" isDestination="false">
        <description>Initiate a magnetometer calibration.</description>
        <param index="1" label="Magnetometers Bitmask" minValue="0" maxValue="255" increment="1">Bitmask of magnetometers to calibrate. Use 0 to calibrate all sensors that can be started (sensors may not start if disabled, unhealthy, etc.). The command will NACK if calibration does not start for a sensor explicitly specified by the bitmask.</param>
        <param index="2" label="Retry on Failure" minValue="0" maxValue="1" increment="1">Automatically retry on failure (0=no retry, 1=retry).</param>
        <param index="3" label="Autosave" minValue="0" maxValue="1" increment="1">Save without user input (0=require input, 1=autosave).</param>
        <param index="4" label="Delay" units="s">Delay.</param>
        <param index="5" label="Autoreboot" minValue="0" maxValue="1" increment="1">Autoreboot (0=user reboot, 1=autoreboot).</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42425" name="MAV_CMD_DO_ACCEPT_MAG_CAL" hasLocation="false" isDestination="false">
        <description>Accept a magnetometer calibration.</description>
        <param index="1" label="Magnetometers Bitmask" minValue="0" maxValue="255" increment="1">Bitmask of magnetometers that calibration is accepted (0 means all).</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42426" name="MAV_CMD_DO_CANCEL_MAG_CAL" hasLocation="false" isDestination="false">
        <description>Cancel a running magnetometer calibration.</description>
        <param index="1" label="Magnetometers Bitmask" minValue="0" maxValue="255" increment="1">Bitmask of magnetometers to cancel a running calibration (0 means all).</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42429" name="MAV_CMD_ACCELCAL_VEHICLE_POS" hasLocation="false" isDestination="false">
        <description>Used when doing accelerometer calibration. When sent to the GCS tells it what position to put the vehicle in. When sent to the vehicle says what position the vehicle is in.</description>
        <param index="1" label="Position" enum="ACCELCAL_VEHICLE_POS">Position.</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42428" name="MAV_CMD_DO_SEND_BANNER" hasLocation="false" isDestination="false">
        <description>Reply with the version banner.</description>
        <param index="1">Empty.</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42427" name="MAV_CMD_SET_FACTORY_TEST_MODE" hasLocation="false" isDestination="false">
        <description>Command autopilot to get into factory test/diagnostic mode.</description>
        <param index="1" label="Test Mode" minValue="0" maxValue="1" increment="1">0: activate test mode, 1: exit test mode.</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42501" name="MAV_CMD_GIMBAL_RESET" hasLocation="false" isDestination="false">
        <description>Causes the gimbal to reset and boot as if it was just powered on.</description>
        <param index="1">Empty.</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42502" name="MAV_CMD_GIMBAL_AXIS_CALIBRATION_STATUS" hasLocation="false" isDestination="false">
        <description>Reports progress and success or failure of gimbal axis calibration procedure.</description>
        <param index="1" label="Axis" enum="GIMBAL_AXIS">Gimbal axis we're reporting calibration progress for.</param>
        <param index="2" label="Progress" units="%" minValue="0" maxValue="100">Current calibration progress for this axis.</param>
        <param index="3" label="Status" enum="GIMBAL_AXIS_CALIBRATION_STATUS">Status of the calibration.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42503" name="MAV_CMD_GIMBAL_REQUEST_AXIS_CALIBRATION" hasLocation="false" isDestination="false">
        <description>Starts commutation calibration on the gimbal.</description>
        <param index="1">Empty.</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42505" name="MAV_CMD_GIMBAL_FULL_RESET" hasLocation="false" isDestination="false">
        <description>Erases gimbal application and parameters.</description>
        <param index="1">Magic number.</param>
        <param index="2">Magic number.</param>
        <param index="3">Magic number.</param>
        <param index="4">Magic number.</param>
        <param index="5">Magic number.</param>
        <param index="6">Magic number.</param>
        <param index="7">Magic number.</param>
      </entry>
      <!-- 42600 used by common.xml -->
      <entry value="42650" name="MAV_CMD_FLASH_BOOTLOADER" hasLocation="false" isDestination="false">
        <description>Update the bootloader</description>
        <param index="1">Empty</param>
        <param index="2">Empty</param>
        <param index="3">Empty</param>
        <param index="4">Empty</param>
        <param index="5" label="Magic Number" increment="1">Magic number - set to 290876 to actually flash</param>
        <param index="6">Empty</param>
        <param index="7">Empty</param>
      </entry>
      <entry value="42651" name="MAV_CMD_BATTERY_RESET" hasLocation="false" isDestination="false">
        <description>Reset battery capacity for batteries that accumulate consumed battery via integration.</description>
        <param index="1" label="battery mask">Bitmask of batteries to reset. Least significant bit is for the first battery.</param>
        <param index="2" label="percentage" minValue="0" maxValue="100" increment="1">Battery percentage remaining to set.</param>
      </entry>
      <entry value="42700" name="MAV_CMD_DEBUG_TRAP" hasLocation="false" isDestination="false">
        <description>Issue a trap signal to the autopilot process, presumably to enter the debugger.</description>
        <param index="1">Magic number - set to 32451 to actually trap.</param>
        <param index="2">Empty.</param>
        <param index="3">Empty.</param>
        <param index="4">Empty.</param>
        <param index="5">Empty.</param>
        <param index="6">Empty.</param>
        <param index="7">Empty.</param>
      </entry>
      <entry value="42701" name="MAV_CMD_SCRIPTING" hasLocation="false" isDestination="false">
        <description>Control onboard scripting.</description>
        <param index="1" enum="SCRIPTING_CMD">Scripting command to execute</param>
      </entry>
      <entry value="42702" name="MAV_CMD_NAV_SCRIPT_TIME" hasLocation="false" isDestination="false">
        <description>Scripting command as NAV command with wait for completion.</description>
        <param index="1" label="command">integer command number (0 to 255)</param>
        <param index="2" label="timeout" units="s">timeout for operation in seconds. Zero means no timeout (0 to 255)</param>
        <param index="3" label="arg1">argument1.</param>
        <param index="4" label="arg2">argument2.</param>
        <param index="5" label="arg3">argument3.</param>
        <param index="6" label="arg4">argument4.</param>
        <param index="7">Empty</param>
      </entry>
      <entry value="42703" name="MAV_CMD_NAV_ATTITUDE_TIME" hasLocation="false" isDestination="false">
        <description>Maintain an attitude for a specified time.</description>
        <param index="1" label="time" units="s">Time to maintain specified attitude and climb rate</param>
        <param index="2" label="roll" units="deg">Roll angle in degrees (positive is lean right, negative is lean left)</param>
        <param index="3" label="pitch" units="deg">Pitch angle in degrees (positive is lean back, negative is lean forward)</param>
        <param index="4" label="yaw" units="deg">Yaw angle</param>
        <param index="5" label="climb_rate" units="m/s">Climb rate</param>
        <param index="6">Empty</param>
        <param index="7">Empty</param>
      </entry>
      <!-- 43000 MAV_CMD_GUIDED_CHANGE_SPEED moved to common.xml -->
      <!-- 43001 MAV_CMD_GUIDED_CHANGE_ALTITUDE moved to common.xml -->
      <!-- 43002 MAV_CMD_GUIDED_CHANGE_HEADING moved to common.xml -->
      <entry value="43005" name="MAV_CMD_SET_HAGL" hasLocation="false" isDestination="false">
        <description>Provide a value for height above ground level. This can be used for things like fixed wing and VTOL landing.</description>
        <param index="1" label="hagl" units="m">Height above ground level.</param>
        <param index="2" label="accuracy" units="m">estimated one standard deviation accuracy of the measurement. Set to NaN if not known.</param>
        <param index="3" label="timeout" units="s">Timeout for this data. The flight controller should only consider this data valid within the timeout window.</param>
        <param index="4">Empty</param>
        <param index="5">Empty</param>
        <param index="6">Empty</param>
        <param index="7">Empty</param>
      </entry>
      <!-- 43003 MAV_CMD_EXTERNAL_POSITION_ESTIMATE moved to common.xml -->
    </enum>
    <enum name="SCRIPTING_CMD">
      <entry value="0" name="SCRIPTING_CMD_REPL_START">
        <description>Start a REPL session.</description>
      </entry>
      <entry value="1" name="SCRIPTING_CMD_REPL_STOP">
        <description>End a REPL session.</description>
      </entry>
      <entry value="2" name="SCRIPTING_CMD_STOP">
        <description>Stop execution of scripts.</description>
      </entry>
      <entry value="3" name="SCRIPTING_CMD_STOP_AND_RESTART">
        <description>Stop execution of scripts and restart.</description>
      </entry>
    </enum>
    <enum name="SECURE_COMMAND_OP">
      <entry value="0" name="SECURE_COMMAND_GET_SESSION_KEY">
        <description>Get an 8 byte session key which is used for remote secure updates which operate on flight controller data such as bootloader public keys. Return data will be 8 bytes on success. The session key remains valid until either the flight controller reboots or another SECURE_COMMAND_GET_SESSION_KEY is run.</description>
      </entry>
      <entry value="1" name="SECURE_COMMAND_GET_REMOTEID_SESSION_KEY">
        <description>Get an 8 byte session key which is used for remote secure updates which operate on RemoteID module data. Return data will be 8 bytes on success. The session key remains valid until either the remote ID module reboots or another SECURE_COMMAND_GET_REMOTEID_SESSION_KEY is run.</description>
      </entry>
      <entry value="2" name="SECURE_COMMAND_REMOVE_PUBLIC_KEYS">
        <description>Remove range of public keys from the bootloader. Command data consists of two bytes, first byte if index of first public key to remove. Second byte is the number of keys to remove. If all keys are removed then secure boot is disabled and insecure firmware can be loaded.</description>
      </entry>
      <entry value="3" name="SECURE_COMMAND_GET_PUBLIC_KEYS">
        <description>Get current public keys from the bootloader. Command data consists of two bytes, first byte is index of first public key to fetch, 2nd byte is number of keys to fetch. Total data needs to fit in data portion of reply (max 6 keys for 32 byte keys). Reply data has the index of the first key in the first byte, followed by the keys. Returned keys may be less than the number of keys requested if there are less keys installed than requested.</description>
      </entry>
      <entry value="4" name="SECURE_COMMAND_SET_PUBLIC_KEYS">
        <description>Set current public keys in the bootloader. Data consists of a one byte public key index followed by the public keys. With 32 byte keys this allows for up to 6 keys to be set in one request. Keys outside of the range that is being set will remain unchanged.</description>
      </entry>
      <entry value="5" name="SECURE_COMMAND_GET_REMOTEID_CONFIG">
        <description>Get config data for remote ID module. This command should be sent to the component ID of the flight controller which will forward it to the RemoteID module either over mavlink or DroneCAN. Data format is specific to the RemoteID implementation, see RemoteID firmware documentation for details.</description>
      </entry>
      <entry value="6" name="SECURE_COMMAND_SET_REMOTEID_CONFIG">
        <description>Set config data for remote ID module. This command should be sent to the component ID of the flight controller which will forward it to the RemoteID module either over mavlink or DroneCAN. Data format is specific to the RemoteID implementation, see RemoteID firmware documentation for details.</description>
      </entry>
      <entry value="7" name="SECURE_COMMAND_FLASH_BOOTLOADER">
        <description>Flash bootloader from local storage. Data is the filename to use for the bootloader. This is intended to be used with MAVFtp to upload a new bootloader to a microSD before flashing.</description>
      </entry>
    </enum>
    <!-- AP_Limits Enums -->
    <enum name="LIMITS_STATE">
      <entry value="0" name="LIMITS_INIT">
        <description>Pre-initialization.</description>
      </entry>
      <entry value="1" name="LIMITS_DISABLED">
        <description>Disabled.</description>
      </entry>
      <entry value="2" name="LIMITS_ENABLED">
        <description>Checking limits.</description>
      </entry>
      <entry value="3" name="LIMITS_TRIGGERED">
        <description>A limit has been breached.</description>
      </entry>
      <entry value="4" name="LIMITS_RECOVERING">
        <description>Taking action e.g. Return/RTL.</description>
      </entry>
      <entry value="5" name="LIMITS_RECOVERED">
        <description>We're no longer in breach of a limit.</description>
      </entry>
    </enum>
    <!-- AP_Limits Modules - power of 2 (1,2,4,8,16,32 etc) so we can send as bitfield -->
    <enum name="LIMIT_MODULE" bitmask="true">
      <entry value="1" name="LIMIT_GPSLOCK">
        <description>Pre-initialization.</description>
      </entry>
      <entry value="2" name="LIMIT_GEOFENCE">
        <description>Disabled.</description>
      </entry>
      <entry value="4" name="LIMIT_ALTITUDE">
        <description>Checking limits.</description>
      </entry>
    </enum>
    <!-- RALLY flags - power of 2 (1,2,4,8,16,32,64,128) so we can send as a bitfield -->
    <enum name="RALLY_FLAGS">
      <description>Flags in RALLY_POINT message.</description>
      <entry value="1" name="FAVORABLE_WIND">
        <description>Flag set when requiring favorable winds for landing.</description>
      </entry>
      <entry value="2" name="LAND_IMMEDIATELY">
        <description>Flag set when plane is to immediately descend to break altitude and land without GCS intervention. Flag not set when plane is to loiter at Rally point until commanded to land.</description>
      </entry>
      <entry value="4" name="ALT_FRAME_VALID">
        <description>True if the following altitude frame value is valid.</description>
      </entry>
      <entry value="24" name="ALT_FRAME">
        <description>2 bit value representing altitude frame. 0: absolute, 1: relative home, 2: relative origin, 3: relative terrain</description>
      </entry>
    </enum>
    <!-- Camera event types -->
    <enum name="CAMERA_STATUS_TYPES">
      <entry value="0" name="CAMERA_STATUS_TYPE_HEARTBEAT">
        <description>Camera heartbeat, announce camera component ID at 1Hz.</description>
      </entry>
      <entry value="1" name="CAMERA_STATUS_TYPE_TRIGGER">
        <description>Camera image triggered.</description>
      </entry>
      <entry value="2" name="CAMERA_STATUS_TYPE_DISCONNECT">
        <description>Camera connection lost.</description>
      </entry>
      <entry value="3" name="CAMERA_STATUS_TYPE_ERROR">
        <description>Camera unknown error.</description>
      </entry>
      <entry value="4" name="CAMERA_STATUS_TYPE_LOWBATT">
        <description>Camera battery low. Parameter p1 shows reported voltage.</description>
      </entry>
      <entry value="5" name="CAMERA_STATUS_TYPE_LOWSTORE">
        <description>Camera storage low. Parameter p1 shows reported shots remaining.</description>
      </entry>
      <entry value="6" name="CAMERA_STATUS_TYPE_LOWSTOREV">
        <description>Camera storage low. Parameter p1 shows reported video minutes remaining.</description>
      </entry>
    </enum>
    <!-- camera feedback flags, a little bit of future-proofing -->
    <enum name="CAMERA_FEEDBACK_FLAGS">
      <entry value="0" name="CAMERA_FEEDBACK_PHOTO">
        <description>Shooting photos, not video.</description>
      </entry>
      <entry value="1" name="CAMERA_FEEDBACK_VIDEO">
        <description>Shooting video, not stills.</description>
      </entry>
      <entry value="2" name="CAMERA_FEEDBACK_BADEXPOSURE">
        <description>Unable to achieve requested exposure (e.g. shutter speed too low).</description>
      </entry>
      <entry value="3" name="CAMERA_FEEDBACK_CLOSEDLOOP">
        <description>Closed loop feedback from camera, we know for sure it has successfully taken a picture.</description>
      </entry>
      <entry value="4" name="CAMERA_FEEDBACK_OPENLOOP">
        <description>Open loop camera, an image trigger has been requested but we can't know for sure it has successfully taken a picture.</description>
      </entry>
    </enum>
    <!-- Gimbal payload enumerations -->
    <enum name="MAV_MODE_GIMBAL">
      <entry value="0" name="MAV_MODE_GIMBAL_UNINITIALIZED">
        <description>Gimbal is powered on but has not started initializing yet.</description>
      </entry>
      <entry value="1" name="MAV_MODE_GIMBAL_CALIBRATING_PITCH">
        <description>Gimbal is currently running calibration on the pitch axis.</description>
      </entry>
      <entry value="2" name="MAV_MODE_GIMBAL_CALIBRATING_ROLL">
        <description>Gimbal is currently running calibration on the roll axis.</description>
      </entry>
      <entry value="3" name="MAV_MODE_GIMBAL_CALIBRATING_YAW">
        <description>Gimbal is currently running calibration on the yaw axis.</description>
      </entry>
      <entry value="4" name="MAV_MODE_GIMBAL_INITIALIZED">
        <description>Gimbal has finished calibrating and initializing, but is relaxed pending reception of first rate command from copter.</description>
      </entry>
      <entry value="5" name="MAV_MODE_GIMBAL_ACTIVE">
        <description>Gimbal is actively stabilizing.</description>
      </entry>
      <entry value="6" name="MAV_MODE_GIMBAL_RATE_CMD_TIMEOUT">
        <description>Gimbal is relaxed because it missed more than 10 expected rate command messages in a row. Gimbal will move back to active mode when it receives a new rate command.</description>
      </entry>
    </enum>
    <enum name="GIMBAL_AXIS">
      <entry value="0" name="GIMBAL_AXIS_YAW">
        <description>Gimbal yaw axis.</description>
      </entry>
      <entry value="1" name="GIMBAL_AXIS_PITCH">
        <description>Gimbal pitch axis.</description>
      </entry>
      <entry value="2" name="GIMBAL_AXIS_ROLL">
        <description>Gimbal roll axis.</description>
      </entry>
    </enum>
    <enum name="GIMBAL_AXIS_CALIBRATION_STATUS">
      <entry value="0" name="GIMBAL_AXIS_CALIBRATION_STATUS_IN_PROGRESS">
        <description>Axis calibration is in progress.</description>
      </entry>
      <entry value="1" name="GIMBAL_AXIS_CALIBRATION_STATUS_SUCCEEDED">
        <description>Axis calibration succeeded.</description>
      </entry>
      <entry value="2" name="GIMBAL_AXIS_CALIBRATION_STATUS_FAILED">
        <description>Axis calibration failed.</description>
      </entry>
    </enum>
    <enum name="GIMBAL_AXIS_CALIBRATION_REQUIRED">
      <entry value="0" name="GIMBAL_AXIS_CALIBRATION_REQUIRED_UNKNOWN">
        <description>Whether or not this axis requires calibration is unknown at this time.</description>
      </entry>
      <entry value="1" name="GIMBAL_AXIS_CALIBRATION_REQUIRED_TRUE">
        <description>This axis requires calibration.</description>
      </entry>
      <entry value="2" name="GIMBAL_AXIS_CALIBRATION_REQUIRED_FALSE">
        <description>This axis does not require calibration.</description>
      </entry>
    </enum>
    <!-- GoPro System Enumerations -->
    <enum name="GOPRO_HEARTBEAT_STATUS">
      <entry value="0" name="GOPRO_HEARTBEAT_STATUS_DISCONNECTED">
        <description>No GoPro connected.</description>
      </entry>
      <entry value="1" name="GOPRO_HEARTBEAT_STATUS_INCOMPATIBLE">
        <description>The detected GoPro is not HeroBus compatible.</description>
      </entry>
      <entry value="2" name="GOPRO_HEARTBEAT_STATUS_CONNECTED">
        <description>A HeroBus compatible GoPro is connected.</description>
      </entry>
      <entry value="3" name="GOPRO_HEARTBEAT_STATUS_ERROR">
        <description>An unrecoverable error was encountered with the connected GoPro, it may require a power cycle.</description>
      </entry>
    </enum>
    <enum name="GOPRO_HEARTBEAT_FLAGS" bitmask="true">
      <!-- each entry is a mask to test a bit in GOPRO_HEARTBEAT_STATUS.flags -->
      <entry value="1" name="GOPRO_FLAG_RECORDING">
        <description>GoPro is currently recording.</description>
      </entry>
    </enum>
    <enum name="GOPRO_REQUEST_STATUS">
      <entry value="0" name="GOPRO_REQUEST_SUCCESS">
        <description>The write message with ID indicated succeeded.</description>
      </entry>
      <entry value="1" name="GOPRO_REQUEST_FAILED">
        <description>The write message with ID indicated failed.</description>
      </entry>
    </enum>
    <enum name="GOPRO_COMMAND">
      <entry value="0" name="GOPRO_COMMAND_POWER">
        <description>(Get/Set).</description>
      </entry>
      <entry value="1" name="GOPRO_COMMAND_CAPTURE_MODE">
        <description>(Get/Set).</description>
      </entry>
      <entry value="2" name="GOPRO_COMMAND_SHUTTER">
        <description>(___/Set).</description>
      </entry>
      <entry value="3" name="GOPRO_COMMAND_BATTERY">
        <description>(Get/___).</description>
      </entry>
      <entry value="4" name="GOPRO_COMMAND_MODEL">
        <description>(Get/___).</description>
      </entry>
      <entry value="5" name="GOPRO_COMMAND_VIDEO_SETTINGS">
        <description>(Get/Set).</description>
        <!-- Packet structure for the four values is as follows byte 0: GOPRO_RESOLUTION byte 1: GOPRO_FRAME_RATE byte 2: GOPRO_FIELD_OF_VIEW byte 3: GOPRO_VIDEO_SETTINGS_FLAGS -->
      </entry>
      <entry value="6" name="GOPRO_COMMAND_LOW_LIGHT">
        <description>(Get/Set).</description>
      </entry>
      <entry value="7" name="GOPRO_COMMAND_PHOTO_RESOLUTION">
        <description>(Get/Set).</description>
      </entry>
      <entry value="8" name="GOPRO_COMMAND_PHOTO_BURST_RATE">
        <description>(Get/Set).</description>
      </entry>
      <entry value="9" name="GOPRO_COMMAND_PROTUNE">
        <description>(Get/Set).</description>
      </entry>
      <entry value="10" name="GOPRO_COMMAND_PROTUNE_WHITE_BALANCE">
        <description>(Get/Set) Hero 3+ Only.</description>
      </entry>
      <entry value="11" name="GOPRO_COMMAND_PROTUNE_COLOUR">
        <description>(Get/Set) Hero 3+ Only.</description>
      </entry>
      <entry value="12" name="GOPRO_COMMAND_PROTUNE_GAIN">
        <description>(Get/Set) Hero 3+ Only.</description>
      </entry>
      <entry value="13" name="GOPRO_COMMAND_PROTUNE_SHARPNESS">
        <description>(Get/Set) Hero 3+ Only.</description>
      </entry>
      <entry value="14" name="GOPRO_COMMAND_PROTUNE_EXPOSURE">
        <description>(Get/Set) Hero 3+ Only.</description>
      </entry>
      <entry value="15" name="GOPRO_COMMAND_TIME">
        <description>(Get/Set).</description>
        <!-- Packet structure for the four values is as follows byte 0...3: uint32_t unix timestamp (byte 0 is MSB) -->
      </entry>
      <entry value="16" name="GOPRO_COMMAND_CHARGING">
        <description>(Get/Set).</description>
      </entry>
    </enum>
    <enum name="GOPRO_CAPTURE_MODE">
      <entry value="0" name="GOPRO_CAPTURE_MODE_VIDEO">
        <description>Video mode.</description>
      </entry>
      <entry value="1" name="GOPRO_CAPTURE_MODE_PHOTO">
        <description>Photo mode.</description>
      </entry>
      <entry value="2" name="GOPRO_CAPTURE_MODE_BURST">
        <description>Burst mode, Hero 3+ only.</description>
      </entry>
      <entry value="3" name="GOPRO_CAPTURE_MODE_TIME_LAPSE">
        <description>Time lapse mode, Hero 3+ only.</description>
      </entry>
      <entry value="4" name="GOPRO_CAPTURE_MODE_MULTI_SHOT">
        <description>Multi shot mode, Hero 4 only.</description>
      </entry>
      <entry value="5" name="GOPRO_CAPTURE_MODE_PLAYBACK">
        <description>Playback mode, Hero 4 only, silver only except when LCD or HDMI is connected to black.</description>
      </entry>
      <entry value="6" name="GOPRO_CAPTURE_MODE_SETUP">
        <description>Playback mode, Hero 4 only.</description>
      </entry>
      <entry value="255" name="GOPRO_CAPTURE_MODE_UNKNOWN">
        <description>Mode not yet known.</description>
      </entry>
    </enum>
    <enum name="GOPRO_RESOLUTION">
      <entry value="0" name="GOPRO_RESOLUTION_480p">
        <description>848 x 480 (480p).</description>
      </entry>
      <entry value="1" name="GOPRO_RESOLUTION_720p">
        <description>1280 x 720 (720p).</description>
      </entry>
      <entry value="2" name="GOPRO_RESOLUTION_960p">
        <description>1280 x 960 (960p).</description>
      </entry>
      <entry value="3" name="GOPRO_RESOLUTION_1080p">
        <description>1920 x 1080 (1080p).</description>
      </entry>
      <entry value="4" name="GOPRO_RESOLUTION_1440p">
        <description>1920 x 1440 (1440p).</description>
      </entry>
      <entry value="5" name="GOPRO_RESOLUTION_2_7k_17_9">
        <description>2704 x 1440 (2.7k-17:9).</description>
      </entry>
      <entry value="6" name="GOPRO_RESOLUTION_2_7k_16_9">
        <description>2704 x 1524 (2.7k-16:9).</description>
      </entry>
      <entry value="7" name="GOPRO_RESOLUTION_2_7k_4_3">
        <description>2704 x 2028 (2.7k-4:3).</description>
      </entry>
      <entry value="8" name="GOPRO_RESOLUTION_4k_16_9">
        <description>3840 x 2160 (4k-16:9).</description>
      </entry>
      <entry value="9" name="GOPRO_RESOLUTION_4k_17_9">
        <description>4096 x 2160 (4k-17:9).</description>
      </entry>
      <entry value="10" name="GOPRO_RESOLUTION_720p_SUPERVIEW">
        <description>1280 x 720 (720p-SuperView).</description>
      </entry>
      <entry value="11" name="GOPRO_RESOLUTION_1080p_SUPERVIEW">
        <description>1920 x 1080 (1080p-SuperView).</description>
      </entry>
      <entry value="12" name="GOPRO_RESOLUTION_2_7k_SUPERVIEW">
        <description>2704 x 1520 (2.7k-SuperView).</description>
      </entry>
      <entry value="13" name="GOPRO_RESOLUTION_4k_SUPERVIEW">
        <description>3840 x 2160 (4k-SuperView).</description>
      </entry>
    </enum>
    <enum name="GOPRO_FRAME_RATE">
      <entry value="0" name="GOPRO_FRAME_RATE_12">
        <description>12 FPS.</description>
      </entry>
      <entry value="1" name="GOPRO_FRAME_RATE_15">
        <description>15 FPS.</description>
      </entry>
      <entry value="2" name="GOPRO_FRAME_RATE_24">
        <description>24 FPS.</description>
      </entry>
      <entry value="3" name="GOPRO_FRAME_RATE_25">
        <description>25 FPS.</description>
      </entry>
      <entry value="4" name="GOPRO_FRAME_RATE_30">
        <description>30 FPS.</description>
      </entry>
      <entry value="5" name="GOPRO_FRAME_RATE_48">
        <description>48 FPS.</description>
      </entry>
      <entry value="6" name="GOPRO_FRAME_RATE_50">
        <description>50 FPS.</description>
      </entry>
      <entry value="7" name="GOPRO_FRAME_RATE_60">
        <description>60 FPS.</description>
      </entry>
      <entry value="8" name="GOPRO_FRAME_RATE_80">
        <description>80 FPS.</description>
      </entry>
      <entry value="9" name="GOPRO_FRAME_RATE_90">
        <description>90 FPS.</description>
      </entry>
      <entry value="10" name="GOPRO_FRAME_RATE_100">
        <description>100 FPS.</description>
      </entry>
      <entry value="11" name="GOPRO_FRAME_RATE_120">
        <description>120 FPS.</description>
      </entry>
      <entry value="12" name="GOPRO_FRAME_RATE_240">
        <description>240 FPS.</description>
      </entry>
      <entry value="13" name="GOPRO_FRAME_RATE_12_5">
        <description>12.5 FPS.</description>
      </entry>
    </enum>
    <enum name="GOPRO_FIELD_OF_VIEW">
      <entry value="0" name="GOPRO_FIELD_OF_VIEW_WIDE">
        <description>0x00: Wide.</description>
      </entry>
      <entry value="1" name="GOPRO_FIELD_OF_VIEW_MEDIUM">
        <description>0x01: Medium.</description>
      </entry>
      <entry value="2" name="GOPRO_FIELD_OF_VIEW_NARROW">
        <description>0x02: Narrow.</description>
      </entry>
    </enum>
    <enum name="GOPRO_VIDEO_SETTINGS_FLAGS" bitmask="true">
      <entry value="1" name="GOPRO_VIDEO_SETTINGS_TV_MODE">
        <description>0=NTSC, 1=PAL.</description>
      </entry>
    </enum>
    <enum name="GOPRO_PHOTO_RESOLUTION">
      <entry value="0" name="GOPRO_PHOTO_RESOLUTION_5MP_MEDIUM">
        <description>5MP Medium.</description>
      </entry>
      <entry value="1" name="GOPRO_PHOTO_RESOLUTION_7MP_MEDIUM">
        <description>7MP Medium.</description>
      </entry>
      <entry value="2" name="GOPRO_PHOTO_RESOLUTION_7MP_WIDE">
        <description>7MP Wide.</description>
      </entry>
      <entry value="3" name="GOPRO_PHOTO_RESOLUTION_10MP_WIDE">
        <description>10MP Wide.</description>
      </entry>
      <entry value="4" name="GOPRO_PHOTO_RESOLUTION_12MP_WIDE">
        <description>12MP Wide.</description>
      </entry>
    </enum>
    <enum name="GOPRO_PROTUNE_WHITE_BALANCE">
      <entry value="0" name="GOPRO_PROTUNE_WHITE_BALANCE_AUTO">
        <description>Auto.</description>
      </entry>
      <entry value="1" name="GOPRO_PROTUNE_WHITE_BALANCE_3000K">
        <description>3000K.</description>
      </entry>
      <entry value="2" name="GOPRO_PROTUNE_WHITE_BALANCE_5500K">
        <description>5500K.</description>
      </entry>
      <entry value="3" name="GOPRO_PROTUNE_WHITE_BALANCE_6500K">
        <description>6500K.</description>
      </entry>
      <entry value="4" name="GOPRO_PROTUNE_WHITE_BALANCE_RAW">
        <description>Camera Raw.</description>
      </entry>
    </enum>
    <enum name="GOPRO_PROTUNE_COLOUR">
      <entry value="0" name="GOPRO_PROTUNE_COLOUR_STANDARD">
        <description>Auto.</description>
      </entry>
      <entry value="1" name="GOPRO_PROTUNE_COLOUR_NEUTRAL">
        <description>Neutral.</description>
      </entry>
    </enum>
    <enum name="GOPRO_PROTUNE_GAIN">
      <entry value="0" name="GOPRO_PROTUNE_GAIN_400">
        <description>ISO 400.</description>
      </entry>
      <entry value="1" name="GOPRO_PROTUNE_GAIN_800">
        <description>ISO 800 (Only Hero 4).</description>
      </entry>
      <entry value="2" name="GOPRO_PROTUNE_GAIN_1600">
        <description>ISO 1600.</description>
      </entry>
      <entry value="3" name="GOPRO_PROTUNE_GAIN_3200">
        <description>ISO 3200 (Only Hero 4).</description>
      </entry>
      <entry value="4" name="GOPRO_PROTUNE_GAIN_6400">
        <description>ISO 6400.</description>
      </entry>
    </enum>
    <enum name="GOPRO_PROTUNE_SHARPNESS">
      <entry value="0" name="GOPRO_PROTUNE_SHARPNESS_LOW">
        <description>Low Sharpness.</description>
      </entry>
      <entry value="1" name="GOPRO_PROTUNE_SHARPNESS_MEDIUM">
        <description>Medium Sharpness.</description>
      </entry>
      <entry value="2" name="GOPRO_PROTUNE_SHARPNESS_HIGH">
        <description>High Sharpness.</description>
      </entry>
    </enum>
    <enum name="GOPRO_PROTUNE_EXPOSURE">
      <entry value="0" name="GOPRO_PROTUNE_EXPOSURE_NEG_5_0">
        <description>-5.0 EV (Hero 3+ Only).</description>
      </entry>
      <entry value="1" name="GOPRO_PROTUNE_EXPOSURE_NEG_4_5">
        <description>-4.5 EV (Hero 3+ Only).</description>
      </entry>
      <entry value="2" name="GOPRO_PROTUNE_EXPOSURE_NEG_4_0">
        <description>-4.0 EV (Hero 3+ Only).</description>
      </entry>
      <entry value="3" name="GOPRO_PROTUNE_EXPOSURE_NEG_3_5">
        <description>-3.5 EV (Hero 3+ Only).</description>
      </entry>
      <entry value="4" name="GOPRO_PROTUNE_EXPOSURE_NEG_3_0">
        <description>-3.0 EV (Hero 3+ Only).</description>
      </entry>
      <entry value="5" name="GOPRO_PROTUNE_EXPOSURE_NEG_2_5">
        <description>-2.5 EV (Hero 3+ Only).</description>
      </entry>
      <entry value="6" name="GOPRO_PROTUNE_EXPOSURE_NEG_2_0">
        <description>-2.0 EV.</description>
      </entry>
      <entry value="7" name="GOPRO_PROTUNE_EXPOSURE_NEG_1_5">
        <description>-1.5 EV.</description>
      </entry>
      <entry value="8" name="GOPRO_PROTUNE_EXPOSURE_NEG_1_0">
        <description>-1.0 EV.</description>
      </entry>
      <entry value="9" name="GOPRO_PROTUNE_EXPOSURE_NEG_0_5">
        <description>-0.5 EV.</description>
      </entry>
      <entry value="10" name="GOPRO_PROTUNE_EXPOSURE_ZERO">
        <description>0.0 EV.</description>
      </entry>
      <entry value="11" name="GOPRO_PROTUNE_EXPOSURE_POS_0_5">
        <description>+0.5 EV.</description>
      </entry>
      <entry value="12" name="GOPRO_PROTUNE_EXPOSURE_POS_1_0">
        <description>+1.0 EV.</description>
      </entry>
      <entry value="13" name="GOPRO_PROTUNE_EXPOSURE_POS_1_5">
        <description>+1.5 EV.</description>
      </entry>
      <entry value="14" name="GOPRO_PROTUNE_EXPOSURE_POS_2_0">
        <description>+2.0 EV.</description>
      </entry>
      <entry value="15" name="GOPRO_PROTUNE_EXPOSURE_POS_2_5">
        <description>+2.5 EV (Hero 3+ Only).</description>
      </entry>
      <entry value="16" name="GOPRO_PROTUNE_EXPOSURE_POS_3_0">
        <description>+3.0 EV (Hero 3+ Only).</description>
      </entry>
      <entry value="17" name="GOPRO_PROTUNE_EXPOSURE_POS_3_5">
        <description>+3.5 EV (Hero 3+ Only).</description>
      </entry>
      <entry value="18" name="GOPRO_PROTUNE_EXPOSURE_POS_4_0">
        <description>+4.0 EV (Hero 3+ Only).</description>
      </entry>
      <entry value="19" name="GOPRO_PROTUNE_EXPOSURE_POS_4_5">
        <description>+4.5 EV (Hero 3+ Only).</description>
      </entry>
      <entry value="20" name="GOPRO_PROTUNE_EXPOSURE_POS_5_0">
        <description>+5.0 EV (Hero 3+ Only).</description>
      </entry>
    </enum>
    <enum name="GOPRO_CHARGING">
      <entry value="0" name="GOPRO_CHARGING_DISABLED">
        <description>Charging disabled.</description>
      </entry>
      <entry value="1" name="GOPRO_CHARGING_ENABLED">
        <description>Charging enabled.</description>
      </entry>
    </enum>
    <enum name="GOPRO_MODEL">
      <entry value="0" name="GOPRO_MODEL_UNKNOWN">
        <description>Unknown gopro model.</description>
      </entry>
      <entry value="1" name="GOPRO_MODEL_HERO_3_PLUS_SILVER">
        <description>Hero 3+ Silver (HeroBus not supported by GoPro).</description>
      </entry>
      <entry value="2" name="GOPRO_MODEL_HERO_3_PLUS_BLACK">
        <description>Hero 3+ Black.</description>
      </entry>
      <entry value="3" name="GOPRO_MODEL_HERO_4_SILVER">
        <description>Hero 4 Silver.</description>
      </entry>
      <entry value="4" name="GOPRO_MODEL_HERO_4_BLACK">
        <description>Hero 4 Black.</description>
      </entry>
    </enum>
    <enum name="GOPRO_BURST_RATE">
      <entry value="0" name="GOPRO_BURST_RATE_3_IN_1_SECOND">
        <description>3 Shots / 1 Second.</description>
      </entry>
      <entry value="1" name="GOPRO_BURST_RATE_5_IN_1_SECOND">
        <description>5 Shots / 1 Second.</description>
      </entry>
      <entry value="2" name="GOPRO_BURST_RATE_10_IN_1_SECOND">
        <description>10 Shots / 1 Second.</description>
      </entry>
      <entry value="3" name="GOPRO_BURST_RATE_10_IN_2_SECOND">
        <description>10 Shots / 2 Second.</description>
      </entry>
      <entry value="4" name="GOPRO_BURST_RATE_10_IN_3_SECOND">
        <description>10 Shots / 3 Second (Hero 4 Only).</description>
      </entry>
      <entry value="5" name="GOPRO_BURST_RATE_30_IN_1_SECOND">
        <description>30 Shots / 1 Second.</description>
      </entry>
      <entry value="6" name="GOPRO_BURST_RATE_30_IN_2_SECOND">
        <description>30 Shots / 2 Second.</description>
      </entry>
      <entry value="7" name="GOPRO_BURST_RATE_30_IN_3_SECOND">
        <description>30 Shots / 3 Second.</description>
      </entry>
      <entry value="8" name="GOPRO_BURST_RATE_30_IN_6_SECOND">
        <description>30 Shots / 6 Second.</description>
      </entry>
    </enum>
    <enum name="MAV_CMD_DO_AUX_FUNCTION_SWITCH_LEVEL">
      <entry value="0" name="MAV_CMD_DO_AUX_FUNCTION_SWITCH_LEVEL_LOW">
        <description>Switch Low.</description>
      </entry>
      <entry value="1" name="MAV_CMD_DO_AUX_FUNCTION_SWITCH_LEVEL_MIDDLE">
        <description>Switch Middle.</description>
      </entry>
      <entry value="2" name="MAV_CMD_DO_AUX_FUNCTION_SWITCH_LEVEL_HIGH">
        <description>Switch High.</description>
      </entry>
    </enum>
    <!-- led control pattern enums (enumeration of specific patterns) -->
    <enum name="LED_CONTROL_PATTERN">
      <entry value="0" name="LED_CONTROL_PATTERN_OFF">
        <description>LED patterns off (return control to regular vehicle control).</description>
      </entry>
      <entry value="1" name="LED_CONTROL_PATTERN_FIRMWAREUPDATE">
        <description>LEDs show pattern during firmware update.</description>
      </entry>
      <entry value="255" name="LED_CONTROL_PATTERN_CUSTOM">
        <description>Custom Pattern using custom bytes fields.</description>
      </entry>
    </enum>
    <!-- EKF_STATUS_FLAGS - these values should be bit-and with the messages flags field to know if flag has been set -->
    <enum name="EKF_STATUS_FLAGS" bitmask="true">
      <description>Flags in EKF_STATUS message.</description>
      <entry value="1" name="EKF_ATTITUDE">
        <description>Set if EKF's attitude estimate is good.</description>
      </entry>
      <entry value="2" name="EKF_VELOCITY_HORIZ">
        <description>Set if EKF's horizontal velocity estimate is good.</description>
      </entry>
      <entry value="4" name="EKF_VELOCITY_VERT">
        <description>Set if EKF's vertical velocity estimate is good.</description>
      </entry>
      <entry value="8" name="EKF_POS_HORIZ_REL">
        <description>Set if EKF's horizontal position (relative) estimate is good.</description>
      </entry>
      <entry value="16" name="EKF_POS_HORIZ_ABS">
        <description>Set if EKF's horizontal position (absolute) estimate is good.</description>
      </entry>
      <entry value="32" name="EKF_POS_VERT_ABS">
        <description>Set if EKF's vertical position (absolute) estimate is good.</description>
      </entry>
      <entry value="64" name="EKF_POS_VERT_AGL">
        <description>Set if EKF's vertical position (above ground) estimate is good.</description>
      </entry>
      <entry value="128" name="EKF_CONST_POS_MODE">
        <description>EKF is in constant position mode and does not know it's absolute or relative position.</description>
      </entry>
      <entry value="256" name="EKF_PRED_POS_HORIZ_REL">
        <description>Set if EKF's predicted horizontal position (relative) estimate is good.</description>
      </entry>
      <entry value="512" name="EKF_PRED_POS_HORIZ_ABS">
        <description>Set if EKF's predicted horizontal position (absolute) estimate is good.</description>
      </entry>
      <entry value="32768" name="EKF_GPS_GLITCHING">
        <description>Set if EKF believes the GPS input data is faulty.</description>
      </entry>
      <entry value="1024" name="EKF_UNINITIALIZED">
        <description>Set if EKF has never been healthy.</description>
      </entry>
    </enum>
    <enum name="PID_TUNING_AXIS">
      <entry value="1" name="PID_TUNING_ROLL"/>
      <entry value="2" name="PID_TUNING_PITCH"/>
      <entry value="3" name="PID_TUNING_YAW"/>
      <entry value="4" name="PID_TUNING_ACCZ"/>
      <entry value="5" name="PID_TUNING_STEER"/>
      <entry value="6" name="PID_TUNING_LANDING"/>
      <entry value="7" name="PID_TUNING_WHEEL_LEFT">
        <description>Left wheel rate.</description>
      </entry>
      <entry value="8" name="PID_TUNING_WHEEL_RIGHT">
        <description>Right wheel rate.</description>
      </entry>
      <entry value="9" name="PID_TUNING_SAIL_HEEL">
        <description>Sailboat heel to mainsail.</description>
      </entry>
      <entry value="10" name="PID_TUNING_VEL_NORTH">
        <description>Velocity north.</description>
      </entry>
      <entry value="11" name="PID_TUNING_VEL_EAST">
        <description>Velocity east.</description>
      </entry>
      <entry value="12" name="PID_TUNING_VEL_DOWN">
        <description>Velocity down.</description>
      </entry>
      <entry value="13" name="PID_TUNING_POS_NORTH">
        <description>Position north.</description>
      </entry>
      <entry value="14" name="PID_TUNING_POS_EAST">
        <description>Position east.</description>
      </entry>
      <entry value="15" name="PID_TUNING_POS_DOWN">
        <description>Position down.</description>
      </entry>
      <entry value="16" name="PID_TUNING_YAW_ANGLE">
        <description>Yaw angle.</description>
      </entry>
    </enum>
    <enum name="MAV_REMOTE_LOG_DATA_BLOCK_COMMANDS">
      <description>Special ACK block numbers control activation of dataflash log streaming.</description>
      <!-- C uses signed integers for enumerations; these constants start at MAX_INT32_T and go down -->
      <!-- 2^31-3 == 2147483645 -->
      <entry value="2147483645" name="MAV_REMOTE_LOG_DATA_BLOCK_STOP">
        <description>UAV to stop sending DataFlash blocks.</description>
      </entry>
      <!-- 2^31-2 == 2147483646 -->
      <entry value="2147483646" name="MAV_REMOTE_LOG_DATA_BLOCK_START">
        <description>UAV to start sending DataFlash blocks.</description>
      </entry>
      <!-- MAV_REMOTE_LOG_DATA_BLOCK_COMMANDS_ENUM_END will be 2^31-1 == 2147483647 -->
    </enum>
    <enum name="MAV_REMOTE_LOG_DATA_BLOCK_STATUSES">
      <description>Possible remote log data block statuses.</description>
      <entry value="0" name="MAV_REMOTE_LOG_DATA_BLOCK_NACK">
        <description>This block has NOT been received.</description>
      </entry>
      <entry value="1" name="MAV_REMOTE_LOG_DATA_BLOCK_ACK">
        <description>This block has been received.</description>
      </entry>
    </enum>
    <enum name="DEVICE_OP_BUSTYPE">
      <description>Bus types for device operations.</description>
      <entry value="0" name="DEVICE_OP_BUSTYPE_I2C">
        <description>I2C Device operation.</description>
      </entry>
      <entry value="1" name="DEVICE_OP_BUSTYPE_SPI">
        <description>SPI Device operation.</description>
      </entry>
    </enum>
    <enum name="DEEPSTALL_STAGE">
      <description>Deepstall flight stage.</description>
      <entry value="0" name="DEEPSTALL_STAGE_FLY_TO_LANDING">
        <description>Flying to the landing point.</description>
      </entry>
      <entry value="1" name="DEEPSTALL_STAGE_ESTIMATE_WIND">
        <description>Building an estimate of the wind.</description>
      </entry>
      <entry value="2" name="DEEPSTALL_STAGE_WAIT_FOR_BREAKOUT">
        <description>Waiting to breakout of the loiter to fly the approach.</description>
      </entry>
      <entry value="3" name="DEEPSTALL_STAGE_FLY_TO_ARC">
        <description>Flying to the first arc point to turn around to the landing point.</description>
      </entry>
      <entry value="4" name="DEEPSTALL_STAGE_ARC">
        <description>Turning around back to the deepstall landing point.</description>
      </entry>
      <entry value="5" name="DEEPSTALL_STAGE_APPROACH">
        <description>Approaching the landing point.</description>
      </entry>
      <entry value="6" name="DEEPSTALL_STAGE_LAND">
        <description>Stalling and steering towards the land point.</description>
      </entry>
    </enum>
    <enum name="PLANE_MODE">
      <description>A mapping of plane flight modes for custom_mode field of heartbeat.</description>
      <entry value="0" name="PLANE_MODE_MANUAL">
        <description>MANUAL</description>
      </entry>
      <entry value="1" name="PLANE_MODE_CIRCLE">
        <description>CIRCLE</description>
      </entry>
      <entry value="2" name="PLANE_MODE_STABILIZE">
        <description>STABILIZE</description>
      </entry>
      <entry value="3" name="PLANE_MODE_TRAINING">
        <description>TRAINING</description>
      </entry>
      <entry value="4" name="PLANE_MODE_ACRO">
        <description>ACRO</description>
      </entry>
      <entry value="5" name="PLANE_MODE_FLY_BY_WIRE_A">
        <description>FBWA</description>
      </entry>
      <entry value="6" name="PLANE_MODE_FLY_BY_WIRE_B">
        <description>FBWB</description>
      </entry>
      <entry value="7" name="PLANE_MODE_CRUISE">
        <description>CRUISE</description>
      </entry>
      <entry value="8" name="PLANE_MODE_AUTOTUNE">
        <description>AUTOTUNE</description>
      </entry>
      <entry value="10" name="PLANE_MODE_AUTO">
        <description>AUTO</description>
      </entry>
      <entry value="11" name="PLANE_MODE_RTL">
        <description>RTL</description>
      </entry>
      <entry value="12" name="PLANE_MODE_LOITER">
        <description>LOITER</description>
      </entry>
      <entry value="13" name="PLANE_MODE_TAKEOFF">
        <description>TAKEOFF</description>
      </entry>
      <entry value="14" name="PLANE_MODE_AVOID_ADSB">
        <description>AVOID ADSB</description>
      </entry>
      <entry value="15" name="PLANE_MODE_GUIDED">
        <description>GUIDED</description>
      </entry>
      <entry value="16" name="PLANE_MODE_INITIALIZING">
        <description>INITIALISING</description>
      </entry>
      <entry value="17" name="PLANE_MODE_QSTABILIZE">
        <description>QSTABILIZE</description>
      </entry>
      <entry value="18" name="PLANE_MODE_QHOVER">
        <description>QHOVER</description>
      </entry>
      <entry value="19" name="PLANE_MODE_QLOITER">
        <description>QLOITER</description>
      </entry>
      <entry value="20" name="PLANE_MODE_QLAND">
        <description>QLAND</description>
      </entry>
      <entry value="21" name="PLANE_MODE_QRTL">
        <description>QRTL</description>
      </entry>
      <entry value="22" name="PLANE_MODE_QAUTOTUNE">
        <description>QAUTOTUNE</description>
      </entry>
      <entry value="23" name="PLANE_MODE_QACRO">
        <description>QACRO</description>
      </entry>
      <entry value="24" name="PLANE_MODE_THERMAL">
        <description>THERMAL</description>
      </entry>
      <entry value="25" name="PLANE_MODE_LOITER_ALT_QLAND">
        <description>LOITER2QLAND</description>
      </entry>
      <entry value="26" name="PLANE_MODE_AUTOLAND">
        <description>AUTOLAND</description>
      </entry>
    </enum>
    <enum name="COPTER_MODE">
      <description>A mapping of copter flight modes for custom_mode field of heartbeat.</description>
      <entry value="0" name="COPTER_MODE_STABILIZE">
        <description>STABILIZE</description>
      </entry>
      <entry value="1" name="COPTER_MODE_ACRO">
        <description>ACRO</description>
      </entry>
      <entry value="2" name="COPTER_MODE_ALT_HOLD">
        <description>ALT HOLD</description>
      </entry>
      <entry value="3" name="COPTER_MODE_AUTO">
        <description>AUTO</description>
      </entry>
      <entry value="4" name="COPTER_MODE_GUIDED">
        <description>GUIDED</description>
      </entry>
      <entry value="5" name="COPTER_MODE_LOITER">
        <description>LOITER</description>
      </entry>
      <entry value="6" name="COPTER_MODE_RTL">
        <description>RTL</description>
      </entry>
      <entry value="7" name="COPTER_MODE_CIRCLE">
        <description>CIRCLE</description>
      </entry>
      <entry value="9" name="COPTER_MODE_LAND">
        <description>LAND</description>
      </entry>
      <entry value="11" name="COPTER_MODE_DRIFT">
        <description>DRIFT</description>
      </entry>
      <entry value="13" name="COPTER_MODE_SPORT">
        <description>SPORT</description>
      </entry>
      <entry value="14" name="COPTER_MODE_FLIP">
        <description>FLIP</description>
      </entry>
      <entry value="15" name="COPTER_MODE_AUTOTUNE">
        <description>AUTOTUNE</description>
      </entry>
      <entry value="16" name="COPTER_MODE_POSHOLD">
        <description>POSHOLD</description>
      </entry>
      <entry value="17" name="COPTER_MODE_BRAKE">
        <description>BRAKE</description>
      </entry>
      <entry value="18" name="COPTER_MODE_THROW">
        <description>THROW</description>
      </entry>
      <entry value="19" name="COPTER_MODE_AVOID_ADSB">
        <description>AVOID ADSB</description>
      </entry>
      <entry value="20" name="COPTER_MODE_GUIDED_NOGPS">
        <description>GUIDED NOGPS</description>
      </entry>
      <entry value="21" name="COPTER_MODE_SMART_RTL">
        <description>SMARTRTL</description>
      </entry>
      <entry value="22" name="COPTER_MODE_FLOWHOLD">
        <description>FLOWHOLD</description>
      </entry>
      <entry value="23" name="COPTER_MODE_FOLLOW">
        <description>FOLLOW</description>
      </entry>
      <entry value="24" name="COPTER_MODE_ZIGZAG">
        <description>ZIGZAG</description>
      </entry>
      <entry value="25" name="COPTER_MODE_SYSTEMID">
        <description>SYSTEMID</description>
      </entry>
      <entry value="26" name="COPTER_MODE_AUTOROTATE">
        <description>AUTOROTATE</description>
      </entry>
      <entry value="27" name="COPTER_MODE_AUTO_RTL">
        <description>AUTO RTL</description>
      </entry>
      <entry value="28" name="COPTER_MODE_TURTLE">
        <description>TURTLE</description>
      </entry>
    </enum>
    <enum name="SUB_MODE">
      <description>A mapping of sub flight modes for custom_mode field of heartbeat.</description>
      <entry value="0" name="SUB_MODE_STABILIZE">
        <description>STABILIZE</description>
      </entry>
      <entry value="1" name="SUB_MODE_ACRO">
        <description>ACRO</description>
      </entry>
      <entry value="2" name="SUB_MODE_ALT_HOLD">
        <description>ALT HOLD</description>
      </entry>
      <entry value="3" name="SUB_MODE_AUTO">
        <description>AUTO</description>
      </entry>
      <entry value="4" name="SUB_MODE_GUIDED">
        <description>GUIDED</description>
      </entry>
      <entry value="7" name="SUB_MODE_CIRCLE">
        <description>CIRCLE</description>
      </entry>
      <entry value="9" name="SUB_MODE_SURFACE">
        <description>SURFACE</description>
      </entry>
      <entry value="16" name="SUB_MODE_POSHOLD">
        <description>POSHOLD</description>
      </entry>
      <entry value="19" name="SUB_MODE_MANUAL">
        <description>MANUAL</description>
      </entry>
      <entry value="20" name="SUB_MODE_MOTORDETECT">
        <description>MOTORDETECT</description>
      </entry>
      <entry value="21" name="SUB_MODE_SURFTRAK">
        <description>SURFTRAK</description>
      </entry>
    </enum>
    <enum name="ROVER_MODE">
      <description>A mapping of rover flight modes for custom_mode field of heartbeat.</description>
      <entry value="0" name="ROVER_MODE_MANUAL">
        <description>MANUAL</description>
      </entry>
      <entry value="1" name="ROVER_MODE_ACRO">
        <description>ACRO</description>
      </entry>
      <entry value="3" name="ROVER_MODE_STEERING">
        <description>STEERING</description>
      </entry>
      <entry value="4" name="ROVER_MODE_HOLD">
        <description>HOLD</description>
      </entry>
      <entry value="5" name="ROVER_MODE_LOITER">
        <description>LOITER</description>
      </entry>
      <entry value="6" name="ROVER_MODE_FOLLOW">
        <description>FOLLOW</description>
      </entry>
      <entry value="7" name="ROVER_MODE_SIMPLE">
        <description>SIMPLE</description>
      </entry>
      <entry value="8" name="ROVER_MODE_DOCK">
        <description>DOCK</description>
      </entry>
      <entry value="9" name="ROVER_MODE_CIRCLE">
        <description>CIRCLE</description>
      </entry>
      <entry value="10" name="ROVER_MODE_AUTO">
        <description>AUTO</description>
      </entry>
      <entry value="11" name="ROVER_MODE_RTL">
        <description>RTL</description>
      </entry>
      <entry value="12" name="ROVER_MODE_SMART_RTL">
        <description>SMART RTL</description>
      </entry>
      <entry value="15" name="ROVER_MODE_GUIDED">
        <description>GUIDED</description>
      </entry>
      <entry value="16" name="ROVER_MODE_INITIALIZING">
        <description>INITIALISING</description>
      </entry>
    </enum>
    <enum name="TRACKER_MODE">
      <description>A mapping of antenna tracker flight modes for custom_mode field of heartbeat.</description>
      <entry value="0" name="TRACKER_MODE_MANUAL">
        <description>MANUAL</description>
      </entry>
      <entry value="1" name="TRACKER_MODE_STOP">
        <description>STOP</description>
      </entry>
      <entry value="2" name="TRACKER_MODE_SCAN">
        <description>SCAN</description>
      </entry>
      <entry value="3" name="TRACKER_MODE_SERVO_TEST">
        <description>SERVO TEST</description>
      </entry>
      <entry value="4" name="TRACKER_MODE_GUIDED">
        <description>GUIDED</description>
      </entry>
      <entry value="10" name="TRACKER_MODE_AUTO">
        <description>AUTO</description>
      </entry>
      <entry value="16" name="TRACKER_MODE_INITIALIZING">
        <description>INITIALISING</description>
      </entry>
    </enum>
    <enum name="OSD_PARAM_CONFIG_TYPE">
      <description>The type of parameter for the OSD parameter editor.</description>
      <entry value="0" name="OSD_PARAM_NONE"/>
      <entry value="1" name="OSD_PARAM_SERIAL_PROTOCOL"/>
      <entry value="2" name="OSD_PARAM_SERVO_FUNCTION"/>
      <entry value="3" name="OSD_PARAM_AUX_FUNCTION"/>
      <entry value="4" name="OSD_PARAM_FLIGHT_MODE"/>
      <entry value="5" name="OSD_PARAM_FAILSAFE_ACTION"/>
      <entry value="6" name="OSD_PARAM_FAILSAFE_ACTION_1"/>
      <entry value="7" name="OSD_PARAM_FAILSAFE_ACTION_2"/>
      <entry value="8" name="OSD_PARAM_NUM_TYPES"/>
    </enum>
    <enum name="OSD_PARAM_CONFIG_ERROR">
      <description>The error type for the OSD parameter editor.</description>
      <entry value="0" name="OSD_PARAM_SUCCESS"/>
      <entry value="1" name="OSD_PARAM_INVALID_SCREEN"/>
      <entry value="2" name="OSD_PARAM_INVALID_PARAMETER_INDEX"/>
      <entry value="3" name="OSD_PARAM_INVALID_PARAMETER"/>
    </enum>
  </enums>
  <messages>
    <message id="150" name="SENSOR_OFFSETS">
      <deprecated since="2022-02" replaced_by="MAG_CAL_REPORT, Accel Parameters, and Gyro Parameters"/>
      <description>Offsets and calibrations values for hardware sensors. This makes it easier to debug the calibration process.</description>
      <field type="int16_t" name="mag_ofs_x">Magnetometer X offset.</field>
      <field type="int16_t" name="mag_ofs_y">Magnetometer Y offset.</field>
      <field type="int16_t" name="mag_ofs_z">Magnetometer Z offset.</field>
      <field type="float" name="mag_declination" units="rad">Magnetic declination.</field>
      <field type="int32_t" name="raw_press">Raw pressure from barometer.</field>
      <field type="int32_t" name="raw_temp">Raw temperature from barometer.</field>
      <field type="float" name="gyro_cal_x">Gyro X calibration.</field>
      <field type="float" name="gyro_cal_y">Gyro Y calibration.</field>
      <field type="float" name="gyro_cal_z">Gyro Z calibration.</field>
      <field type="float" name="accel_cal_x">Accel X calibration.</field>
      <field type="float" name="accel_cal_y">Accel Y calibration.</field>
      <field type="float" name="accel_cal_z">Accel Z calibration.</field>
    </message>
    <message id="151" name="SET_MAG_OFFSETS">
      <deprecated since="2014-07" replaced_by="MAV_CMD_PREFLIGHT_SET_SENSOR_OFFSETS"/>
      <description>Set the magnetometer offsets</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="int16_t" name="mag_ofs_x">Magnetometer X offset.</field>
      <field type="int16_t" name="mag_ofs_y">Magnetometer Y offset.</field>
      <field type="int16_t" name="mag_ofs_z">Magnetometer Z offset.</field>
    </message>
    <message id="152" name="MEMINFO">
      <description>State of autopilot RAM.</description>
      <field type="uint16_t" name="brkval">Heap top.</field>
      <field type="uint16_t" name="freemem" units="bytes">Free memory.</field>
      <extensions/>
      <field type="uint32_t" name="freemem32" units="bytes">Free memory (32 bit).</field>
    </message>
    <message id="153" name="AP_ADC">
      <description>Raw ADC output.</description>
      <field type="uint16_t" name="adc1">ADC output 1.</field>
      <field type="uint16_t" name="adc2">ADC output 2.</field>
      <field type="uint16_t" name="adc3">ADC output 3.</field>
      <field type="uint16_t" name="adc4">ADC output 4.</field>
      <field type="uint16_t" name="adc5">ADC output 5.</field>
      <field type="uint16_t" name="adc6">ADC output 6.</field>
    </message>
    <!-- Camera Controller Messages -->
    <message id="154" name="DIGICAM_CONFIGURE">
      <description>Configure on-board Camera Control System.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint8_t" name="mode">Mode enumeration from 1 to N //P, TV, AV, M, etc. (0 means ignore).</field>
      <field type="uint16_t" name="shutter_speed">Divisor number //e.g. 1000 means 1/1000 (0 means ignore).</field>
      <field type="uint8_t" name="aperture">F stop number x 10 //e.g. 28 means 2.8 (0 means ignore).</field>
      <field type="uint8_t" name="iso">ISO enumeration from 1 to N //e.g. 80, 100, 200, Etc (0 means ignore).</field>
      <field type="uint8_t" name="exposure_type">Exposure type enumeration from 1 to N (0 means ignore).</field>
      <field type="uint8_t" name="command_id">Command Identity (incremental loop: 0 to 255). //A command sent multiple times will be executed or pooled just once.</field>
      <field type="uint8_t" name="engine_cut_off" units="ds">Main engine cut-off time before camera trigger (0 means no cut-off).</field>
      <field type="uint8_t" name="extra_param">Extra parameters enumeration (0 means ignore).</field>
      <field type="float" name="extra_value">Correspondent value to given extra_param.</field>
    </message>
    <message id="155" name="DIGICAM_CONTROL">
      <description>Control on-board Camera Control System to take shots.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint8_t" name="session">0: stop, 1: start or keep it up //Session control e.g. show/hide lens.</field>
      <field type="uint8_t" name="zoom_pos">1 to N //Zoom's absolute position (0 means ignore).</field>
      <field type="int8_t" name="zoom_step">-100 to 100 //Zooming step value to offset zoom from the current position.</field>
      <field type="uint8_t" name="focus_lock">0: unlock focus or keep unlocked, 1: lock focus or keep locked, 3: re-lock focus.</field>
      <field type="uint8_t" name="shot">0: ignore, 1: shot or start filming.</field>
      <field type="uint8_t" name="command_id">Command Identity (incremental loop: 0 to 255)//A command sent multiple times will be executed or pooled just once.</field>
      <field type="uint8_t" name="extra_param">Extra parameters enumeration (0 means ignore).</field>
      <field type="float" name="extra_value">Correspondent value to given extra_param.</field>
    </message>
    <!-- Camera Mount Messages -->
    <message id="156" name="MOUNT_CONFIGURE">
      <description>Message to configure a camera mount, directional antenna, etc.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint8_t" name="mount_mode" enum="MAV_MOUNT_MODE">Mount operating mode.</field>
      <field type="uint8_t" name="stab_roll">(1 = yes, 0 = no).</field>
      <field type="uint8_t" name="stab_pitch">(1 = yes, 0 = no).</field>
      <field type="uint8_t" name="stab_yaw">(1 = yes, 0 = no).</field>
    </message>
    <message id="157" name="MOUNT_CONTROL">
      <description>Message to control a camera mount, directional antenna, etc.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="int32_t" name="input_a">Pitch (centi-degrees) or lat (degE7), depending on mount mode.</field>
      <field type="int32_t" name="input_b">Roll (centi-degrees) or lon (degE7) depending on mount mode.</field>
      <field type="int32_t" name="input_c">Yaw (centi-degrees) or alt (cm) depending on mount mode.</field>
      <field type="uint8_t" name="save_position">If "1" it will save current trimmed position on EEPROM (just valid for NEUTRAL and LANDING).</field>
    </message>
    <message id="158" name="MOUNT_STATUS">
      <description>Message with some status from autopilot to GCS about camera or antenna mount.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="int32_t" name="pointing_a" units="cdeg">Pitch.</field>
      <field type="int32_t" name="pointing_b" units="cdeg">Roll.</field>
      <field type="int32_t" name="pointing_c" units="cdeg">Yaw.</field>
      <extensions/>
      <field type="uint8_t" name="mount_mode" enum="MAV_MOUNT_MODE">Mount operating mode.</field>
    </message>
    <!-- geo-fence messages -->
    <message id="160" name="FENCE_POINT">
      <description>A fence point. Used to set a point when from GCS -&gt; MAV. Also used to return a point from MAV -&gt; GCS.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint8_t" name="idx">Point index (first point is 1, 0 is for return point).</field>
      <field type="uint8_t" name="count">Total number of points (for sanity checking).</field>
      <field type="float" name="lat" units="deg">Latitude of point.</field>
      <field type="float" name="lng" units="deg">Longitude of point.</field>
    </message>
    <message id="161" name="FENCE_FETCH_POINT">
      <description>Request a current fence point from MAV.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint8_t" name="idx">Point index (first point is 1, 0 is for return point).</field>
    </message>
    <message id="163" name="AHRS">
      <description>Status of DCM attitude estimator.</description>
      <field type="float" name="omegaIx" units="rad/s">X gyro drift estimate.</field>
      <field type="float" name="omegaIy" units="rad/s">Y gyro drift estimate.</field>
      <field type="float" name="omegaIz" units="rad/s">Z gyro drift estimate.</field>
      <field type="float" name="accel_weight">Average accel_weight.</field>
      <field type="float" name="renorm_val">Average renormalisation value.</field>
      <field type="float" name="error_rp">Average error_roll_pitch value.</field>
      <field type="float" name="error_yaw">Average error_yaw value.</field>
    </message>
    <message id="164" name="SIMSTATE">
      <description>Status of simulation environment, if used.</description>
      <field type="float" name="roll" units="rad">Roll angle.</field>
      <field type="float" name="pitch" units="rad">Pitch angle.</field>
      <field type="float" name="yaw" units="rad">Yaw angle.</field>
      <field type="float" name="xacc" units="m/s/s">X acceleration.</field>
      <field type="float" name="yacc" units="m/s/s">Y acceleration.</field>
      <field type="float" name="zacc" units="m/s/s">Z acceleration.</field>
      <field type="float" name="xgyro" units="rad/s">Angular speed around X axis.</field>
      <field type="float" name="ygyro" units="rad/s">Angular speed around Y axis.</field>
      <field type="float" name="zgyro" units="rad/s">Angular speed around Z axis.</field>
      <field type="int32_t" name="lat" units="degE7">Latitude.</field>
      <field type="int32_t" name="lng" units="degE7">Longitude.</field>
    </message>
    <message id="165" name="HWSTATUS">
      <deprecated since="2022-09" replaced_by="POWER_STATUS">POWER_STATUS+SYS_STATUS form a superset of the fields in this message.</deprecated>
      <description>Status of key hardware.</description>
      <field type="uint16_t" name="Vcc" units="mV">Board voltage.</field>
      <field type="uint8_t" name="I2Cerr">I2C error count.</field>
    </message>
    <message id="166" name="RADIO">
      <superseded since="2013-06" replaced_by="RADIO_STATUS"/>
      <description>Status generated by radio.</description>
      <field type="uint8_t" name="rssi">Local signal strength.</field>
      <field type="uint8_t" name="remrssi">Remote signal strength.</field>
      <field type="uint8_t" name="txbuf" units="%">Remaining free transmitter buffer space.</field>
      <field type="uint8_t" name="noise">Background noise level.</field>
      <field type="uint8_t" name="remnoise">Remote background noise level.</field>
      <field type="uint16_t" name="rxerrors">Receive errors.</field>
      <field type="uint16_t" name="fixed">Count of error corrected packets.</field>
    </message>
    <!-- AP_Limits status -->
    <message id="167" name="LIMITS_STATUS">
      <description>Status of AP_Limits. Sent in extended status stream when AP_Limits is enabled.</description>
      <field type="uint8_t" name="limits_state" enum="LIMITS_STATE">State of AP_Limits.</field>
      <field type="uint32_t" name="last_trigger" units="ms">Time (since boot) of last breach.</field>
      <field type="uint32_t" name="last_action" units="ms">Time (since boot) of last recovery action.</field>
      <field type="uint32_t" name="last_recovery" units="ms">Time (since boot) of last successful recovery.</field>
      <field type="uint32_t" name="last_clear" units="ms">Time (since boot) of last all-clear.</field>
      <field type="uint16_t" name="breach_count">Number of fence breaches.</field>
      <field type="uint8_t" name="mods_enabled" enum="LIMIT_MODULE">AP_Limit_Module bitfield of enabled modules.</field>
      <field type="uint8_t" name="mods_required" enum="LIMIT_MODULE">AP_Limit_Module bitfield of required modules.</field>
      <field type="uint8_t" name="mods_triggered" enum="LIMIT_MODULE">AP_Limit_Module bitfield of triggered modules.</field>
    </message>
    <message id="168" name="WIND">
      <description>Wind estimation.</description>
      <field type="float" name="direction" units="deg">Wind direction (that wind is coming from).</field>
      <field type="float" name="speed" units="m/s">Wind speed in ground plane.</field>
      <field type="float" name="speed_z" units="m/s">Vertical wind speed.</field>
    </message>
    <message id="169" name="DATA16">
      <description>Data packet, size 16.</description>
      <field type="uint8_t" name="type">Data type.</field>
      <field type="uint8_t" name="len" units="bytes">Data length.</field>
      <field type="uint8_t[16]" name="data">Raw data.</field>
    </message>
    <message id="170" name="DATA32">
      <description>Data packet, size 32.</description>
      <field type="uint8_t" name="type">Data type.</field>
      <field type="uint8_t" name="len" units="bytes">Data length.</field>
      <field type="uint8_t[32]" name="data">Raw data.</field>
    </message>
    <message id="171" name="DATA64">
      <description>Data packet, size 64.</description>
      <field type="uint8_t" name="type">Data type.</field>
      <field type="uint8_t" name="len" units="bytes">Data length.</field>
      <field type="uint8_t[64]" name="data">Raw data.</field>
    </message>
    <message id="172" name="DATA96">
      <description>Data packet, size 96.</description>
      <field type="uint8_t" name="type">Data type.</field>
      <field type="uint8_t" name="len" units="bytes">Data length.</field>
      <field type="uint8_t[96]" name="data">Raw data.</field>
    </message>
    <message id="173" name="RANGEFINDER">
      <description>Rangefinder reporting.</description>
      <field type="float" name="distance" units="m">Distance.</field>
      <field type="float" name="voltage" units="V">Raw voltage if available, zero otherwise.</field>
    </message>
    <message id="174" name="AIRSPEED_AUTOCAL">
      <description>Airspeed auto-calibration.</description>
      <field type="float" name="vx" units="m/s">GPS velocity north.</field>
      <field type="float" name="vy" units="m/s">GPS velocity east.</field>
      <field type="float" name="vz" units="m/s">GPS velocity down.</field>
      <field type="float" name="diff_pressure" units="Pa">Differential pressure.</field>
      <field type="float" name="EAS2TAS">Estimated to true airspeed ratio.</field>
      <field type="float" name="ratio">Airspeed ratio.</field>
      <field type="float" name="state_x">EKF state x.</field>
      <field type="float" name="state_y">EKF state y.</field>
      <field type="float" name="state_z">EKF state z.</field>
      <field type="float" name="Pax">EKF Pax.</field>
      <field type="float" name="Pby">EKF Pby.</field>
      <field type="float" name="Pcz">EKF Pcz.</field>
    </message>
    <!-- Rally point messages -->
    <message id="175" name="RALLY_POINT">
      <description>A rally point. Used to set a point when from GCS -&gt; MAV. Also used to return a point from MAV -&gt; GCS.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint8_t" name="idx">Point index (first point is 0).</field>
      <field type="uint8_t" name="count">Total number of points (for sanity checking).</field>
      <field type="int32_t" name="lat" units="degE7">Latitude of point.</field>
      <field type="int32_t" name="lng" units="degE7">Longitude of point.</field>
      <field type="int16_t" name="alt" units="m">Transit / loiter altitude relative to home.</field>
      <!-- Path planned landings are still in the future, but we want these fields ready: -->
      <field type="int16_t" name="break_alt" units="m">Break altitude relative to home.</field>
      <field type="uint16_t" name="land_dir" units="cdeg">Heading to aim for when landing.</field>
      <field type="uint8_t" name="flags" enum="RALLY_FLAGS">Configuration flags.</field>
    </message>
    <message id="176" name="RALLY_FETCH_POINT">
      <description>Request a current rally point from MAV. MAV should respond with a RALLY_POINT message. MAV should not respond if the request is invalid.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint8_t" name="idx">Point index (first point is 0).</field>
    </message>
    <message id="177" name="COMPASSMOT_STATUS">
      <description>Status of compassmot calibration.</description>
      <field type="uint16_t" name="throttle" units="d%">Throttle.</field>
      <field type="float" name="current" units="A">Current.</field>
      <field type="uint16_t" name="interference" units="%">Interference.</field>
      <field type="float" name="CompensationX">Motor Compensation X.</field>
      <field type="float" name="CompensationY">Motor Compensation Y.</field>
      <field type="float" name="CompensationZ">Motor Compensation Z.</field>
    </message>
    <message id="178" name="AHRS2">
      <description>Status of secondary AHRS filter if available.</description>
      <field type="float" name="roll" units="rad">Roll angle.</field>
      <field type="float" name="pitch" units="rad">Pitch angle.</field>
      <field type="float" name="yaw" units="rad">Yaw angle.</field>
      <field type="float" name="altitude" units="m">Altitude (MSL).</field>
      <field type="int32_t" name="lat" units="degE7">Latitude.</field>
      <field type="int32_t" name="lng" units="degE7">Longitude.</field>
    </message>
    <!-- camera event message from CCB to autopilot: for image trigger events but also things like heartbeat, error, low power, full card, etc -->
    <message id="179" name="CAMERA_STATUS">
      <description>Camera Event.</description>
      <field type="uint64_t" name="time_usec" units="us">Image timestamp (since UNIX epoch, according to camera clock).</field>
      <field type="uint8_t" name="target_system">System ID.</field>
      <!-- support multiple concurrent vehicles -->
      <field type="uint8_t" name="cam_idx">Camera ID.</field>
      <!-- component ID, to support multiple cameras -->
      <field type="uint16_t" name="img_idx">Image index.</field>
      <!-- per camera image index, should be unique+sequential within a mission, preferably non-wrapping -->
      <field type="uint8_t" name="event_id" enum="CAMERA_STATUS_TYPES">Event type.</field>
      <field type="float" name="p1">Parameter 1 (meaning depends on event_id, see CAMERA_STATUS_TYPES enum).</field>
      <field type="float" name="p2">Parameter 2 (meaning depends on event_id, see CAMERA_STATUS_TYPES enum).</field>
      <field type="float" name="p3">Parameter 3 (meaning depends on event_id, see CAMERA_STATUS_TYPES enum).</field>
      <field type="float" name="p4">Parameter 4 (meaning depends on event_id, see CAMERA_STATUS_TYPES enum).</field>
    </message>
    <!-- camera feedback message - can be originated from CCB (in response to a CAMERA_STATUS), or directly from the autopilot as part of a DO_DIGICAM_CONTROL-->
    <message id="180" name="CAMERA_FEEDBACK">
      <description>Camera Capture Feedback.</description>
      <field type="uint64_t" name="time_usec" units="us">Image timestamp (since UNIX epoch), as passed in by CAMERA_STATUS message (or autopilot if no CCB).</field>
      <field type="uint8_t" name="target_system">System ID.</field>
      <!-- support multiple concurrent vehicles -->
      <field type="uint8_t" name="cam_idx">Camera ID.</field>
      <!-- component ID, to support multiple cameras -->
      <field type="uint16_t" name="img_idx">Image index.</field>
      <!-- per camera image index, should be unique+sequential within a mission, preferably non-wrapping -->
      <field type="int32_t" name="lat" units="degE7">Latitude.</field>
      <field type="int32_t" name="lng" units="degE7">Longitude.</field>
      <field type="float" name="alt_msl" units="m">Altitude (MSL).</field>
      <field type="float" name="alt_rel" units="m">Altitude (Relative to HOME location).</field>
      <field type="float" name="roll" units="deg">Camera Roll angle (earth frame, +-180).</field>
      <!-- initially only supporting fixed cameras, in future we'll need feedback messages from the gimbal so we can include that offset here -->
      <field type="float" name="pitch" units="deg">Camera Pitch angle (earth frame, +-180).</field>
      <!-- initially only supporting fixed cameras, in future we'll need feedback messages from the gimbal so we can include that offset here -->
      <field type="float" name="yaw" units="deg">Camera Yaw (earth frame, 0-360, true).</field>
      <!-- initially only supporting fixed cameras, in future we'll need feedback messages from the gimbal so we can include that offset here -->
      <field type="float" name="foc_len" units="mm">Focal Length.</field>
      <!-- per-image to support zooms. Zero means fixed focal length or unknown. Should be true mm, not scaled to 35mm film equivalent -->
      <field type="uint8_t" name="flags" enum="CAMERA_FEEDBACK_FLAGS">Feedback flags.</field>
      <!-- future proofing -->
      <extensions/>
      <field type="uint16_t" name="completed_captures">Completed image captures.</field>
    </message>
    <message id="181" name="BATTERY2">
      <deprecated since="2017-04" replaced_by="BATTERY_STATUS"/>
      <description>2nd Battery status</description>
      <field type="uint16_t" name="voltage" units="mV">Voltage.</field>
      <field type="int16_t" name="current_battery" units="cA">Battery current, -1: autopilot does not measure the current.</field>
    </message>
    <message id="182" name="AHRS3">
      <description>Status of third AHRS filter if available. This is for ANU research group (Ali and Sean).</description>
      <field type="float" name="roll" units="rad">Roll angle.</field>
      <field type="float" name="pitch" units="rad">Pitch angle.</field>
      <field type="float" name="yaw" units="rad">Yaw angle.</field>
      <field type="float" name="altitude" units="m">Altitude (MSL).</field>
      <field type="int32_t" name="lat" units="degE7">Latitude.</field>
      <field type="int32_t" name="lng" units="degE7">Longitude.</field>
      <field type="float" name="v1">Test variable1.</field>
      <field type="float" name="v2">Test variable2.</field>
      <field type="float" name="v3">Test variable3.</field>
      <field type="float" name="v4">Test variable4.</field>
    </message>
    <message id="183" name="AUTOPILOT_VERSION_REQUEST">
      <description>Request the autopilot version from the system/component.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
    </message>
    <!-- remote log messages -->
    <message id="184" name="REMOTE_LOG_DATA_BLOCK">
      <description>Send a block of log data to remote location.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint32_t" name="seqno" enum="MAV_REMOTE_LOG_DATA_BLOCK_COMMANDS">Log data block sequence number.</field>
      <field type="uint8_t[200]" name="data">Log data block.</field>
    </message>
    <message id="185" name="REMOTE_LOG_BLOCK_STATUS">
      <description>Send Status of each log block that autopilot board might have sent.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint32_t" name="seqno">Log data block sequence number.</field>
      <field type="uint8_t" name="status" enum="MAV_REMOTE_LOG_DATA_BLOCK_STATUSES">Log data block status.</field>
    </message>
    <message id="186" name="LED_CONTROL">
      <description>Control vehicle LEDs.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint8_t" name="instance">Instance (LED instance to control or 255 for all LEDs).</field>
      <field type="uint8_t" name="pattern">Pattern (see LED_PATTERN_ENUM).</field>
      <field type="uint8_t" name="custom_len">Custom Byte Length.</field>
      <field type="uint8_t[24]" name="custom_bytes">Custom Bytes.</field>
    </message>
    <message id="191" name="MAG_CAL_PROGRESS">
      <description>Reports progress of compass calibration.</description>
      <field type="uint8_t" name="compass_id" instance="true">Compass being calibrated.</field>
      <field type="uint8_t" name="cal_mask">Bitmask of compasses being calibrated.</field>
      <field type="uint8_t" name="cal_status" enum="MAG_CAL_STATUS">Calibration Status.</field>
      <field type="uint8_t" name="attempt">Attempt number.</field>
      <field type="uint8_t" name="completion_pct" units="%">Completion percentage.</field>
      <field type="uint8_t[10]" name="completion_mask">Bitmask of sphere sections (see http://en.wikipedia.org/wiki/Geodesic_grid).</field>
      <field type="float" name="direction_x">Body frame direction vector for display.</field>
      <field type="float" name="direction_y">Body frame direction vector for display.</field>
      <field type="float" name="direction_z">Body frame direction vector for display.</field>
    </message>
    <!-- 192 MAG_CAL_REPORT moved to common.xml -->
    <!-- EKF status message from autopilot to GCS. -->
    <message id="193" name="EKF_STATUS_REPORT">
      <description>EKF Status message including flags and variances.</description>
      <field type="uint16_t" name="flags" enum="EKF_STATUS_FLAGS">Flags.</field>
      <!-- supported flags see EKF_STATUS_FLAGS enum -->
      <field type="float" name="velocity_variance">Velocity variance.</field>
      <!-- below 0.5 is good, 0.5~0.79 is warning, 0.8 or higher is bad -->
      <field type="float" name="pos_horiz_variance">Horizontal Position variance.</field>
      <field type="float" name="pos_vert_variance">Vertical Position variance.</field>
      <field type="float" name="compass_variance">Compass variance.</field>
      <field type="float" name="terrain_alt_variance">Terrain Altitude variance.</field>
      <extensions/>
      <field type="float" name="airspeed_variance">Airspeed variance.</field>
    </message>
    <!-- realtime PID tuning message -->
    <message id="194" name="PID_TUNING">
      <description>PID tuning information.</description>
      <field type="uint8_t" name="axis" enum="PID_TUNING_AXIS" instance="true">Axis.</field>
      <field type="float" name="desired">Desired rate.</field>
      <field type="float" name="achieved">Achieved rate.</field>
      <field type="float" name="FF">FF component.</field>
      <field type="float" name="P">P component.</field>
      <field type="float" name="I">I component.</field>
      <field type="float" name="D">D component.</field>
      <extensions/>
      <field type="float" name="SRate">Slew rate.</field>
      <field type="float" name="PDmod">P/D oscillation modifier.</field>
    </message>
    <message id="195" name="DEEPSTALL">
      <description>Deepstall path planning.</description>
      <field type="int32_t" name="landing_lat" units="degE7">Landing latitude.</field>
      <field type="int32_t" name="landing_lon" units="degE7">Landing longitude.</field>
      <field type="int32_t" name="path_lat" units="degE7">Final heading start point, latitude.</field>
      <field type="int32_t" name="path_lon" units="degE7">Final heading start point, longitude.</field>
      <field type="int32_t" name="arc_entry_lat" units="degE7">Arc entry point, latitude.</field>
      <field type="int32_t" name="arc_entry_lon" units="degE7">Arc entry point, longitude.</field>
      <field type="float" name="altitude" units="m">Altitude.</field>
      <field type="float" name="expected_travel_distance" units="m">Distance the aircraft expects to travel during the deepstall.</field>
      <field type="float" name="cross_track_error" units="m">Deepstall cross track error (only valid when in DEEPSTALL_STAGE_LAND).</field>
      <field type="uint8_t" name="stage" enum="DEEPSTALL_STAGE">Deepstall stage.</field>
    </message>
    <message id="200" name="GIMBAL_REPORT">
      <description>3 axis gimbal measurements.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="float" name="delta_time" units="s">Time since last update.</field>
      <field type="float" name="delta_angle_x" units="rad">Delta angle X.</field>
      <field type="float" name="delta_angle_y" units="rad">Delta angle Y.</field>
      <field type="float" name="delta_angle_z" units="rad">Delta angle X.</field>
      <field type="float" name="delta_velocity_x" units="m/s">Delta velocity X.</field>
      <field type="float" name="delta_velocity_y" units="m/s">Delta velocity Y.</field>
      <field type="float" name="delta_velocity_z" units="m/s">Delta velocity Z.</field>
      <field type="float" name="joint_roll" units="rad">Joint ROLL.</field>
      <field type="float" name="joint_el" units="rad">Joint EL.</field>
      <field type="float" name="joint_az" units="rad">Joint AZ.</field>
    </message>
    <message id="201" name="GIMBAL_CONTROL">
      <description>Control message for rate gimbal.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="float" name="demanded_rate_x" units="rad/s">Demanded angular rate X.</field>
      <field type="float" name="demanded_rate_y" units="rad/s">Demanded angular rate Y.</field>
      <field type="float" name="demanded_rate_z" units="rad/s">Demanded angular rate Z.</field>
    </message>
    <message id="214" name="GIMBAL_TORQUE_CMD_REPORT">
      <description>100 Hz gimbal torque command telemetry.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="int16_t" name="rl_torque_cmd">Roll Torque Command.</field>
      <field type="int16_t" name="el_torque_cmd">Elevation Torque Command.</field>
      <field type="int16_t" name="az_torque_cmd">Azimuth Torque Command.</field>
    </message>
    <!-- GoPro Messages -->
    <message id="215" name="GOPRO_HEARTBEAT">
      <description>Heartbeat from a HeroBus attached GoPro.</description>
      <field type="uint8_t" name="status" enum="GOPRO_HEARTBEAT_STATUS">Status.</field>
      <field type="uint8_t" name="capture_mode" enum="GOPRO_CAPTURE_MODE">Current capture mode.</field>
      <field type="uint8_t" name="flags" enum="GOPRO_HEARTBEAT_FLAGS">Additional status bits.</field>
      <!-- see GOPRO_HEARTBEAT_FLAGS -->
    </message>
    <message id="216" name="GOPRO_GET_REQUEST">
      <description>Request a GOPRO_COMMAND response from the GoPro.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint8_t" name="cmd_id" enum="GOPRO_COMMAND">Command ID.</field>
    </message>
    <message id="217" name="GOPRO_GET_RESPONSE">
      <description>Response from a GOPRO_COMMAND get request.</description>
      <field type="uint8_t" name="cmd_id" enum="GOPRO_COMMAND">Command ID.</field>
      <field type="uint8_t" name="status" enum="GOPRO_REQUEST_STATUS">Status.</field>
      <field type="uint8_t[4]" name="value">Value.</field>
    </message>
    <message id="218" name="GOPRO_SET_REQUEST">
      <description>Request to set a GOPRO_COMMAND with a desired.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint8_t" name="cmd_id" enum="GOPRO_COMMAND">Command ID.</field>
      <field type="uint8_t[4]" name="value">Value.</field>
    </message>
    <message id="219" name="GOPRO_SET_RESPONSE">
      <description>Response from a GOPRO_COMMAND set request.</description>
      <field type="uint8_t" name="cmd_id" enum="GOPRO_COMMAND">Command ID.</field>
      <field type="uint8_t" name="status" enum="GOPRO_REQUEST_STATUS">Status.</field>
    </message>
    <!-- 219 to 224 RESERVED for more GOPRO-->
    <!-- 225 EFI_STATUS moved to common.xml -->
    <message id="226" name="RPM">
      <description>RPM sensor output.</description>
      <field type="float" name="rpm1">RPM Sensor1.</field>
      <field type="float" name="rpm2">RPM Sensor2.</field>
    </message>
    <!-- ardupilot specific mavlink2 messages starting at 11000-->
    <message id="11000" name="DEVICE_OP_READ">
      <description>Read registers for a device.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint32_t" name="request_id">Request ID - copied to reply.</field>
      <field type="uint8_t" name="bustype" enum="DEVICE_OP_BUSTYPE">The bus type.</field>
      <field type="uint8_t" name="bus">Bus number.</field>
      <field type="uint8_t" name="address">Bus address.</field>
      <field type="char[40]" name="busname">Name of device on bus (for SPI).</field>
      <field type="uint8_t" name="regstart">First register to read.</field>
      <field type="uint8_t" name="count">Count of registers to read.</field>
      <extensions/>
      <field type="uint8_t" name="bank">Bank number.</field>
    </message>
    <message id="11001" name="DEVICE_OP_READ_REPLY">
      <description>Read registers reply.</description>
      <field type="uint32_t" name="request_id">Request ID - copied from request.</field>
      <field type="uint8_t" name="result">0 for success, anything else is failure code.</field>
      <field type="uint8_t" name="regstart">Starting register.</field>
      <field type="uint8_t" name="count">Count of bytes read.</field>
      <field type="uint8_t[128]" name="data">Reply data.</field>
      <extensions/>
      <field type="uint8_t" name="bank">Bank number.</field>
    </message>
    <message id="11002" name="DEVICE_OP_WRITE">
      <description>Write registers for a device.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint32_t" name="request_id">Request ID - copied to reply.</field>
      <field type="uint8_t" name="bustype" enum="DEVICE_OP_BUSTYPE">The bus type.</field>
      <field type="uint8_t" name="bus">Bus number.</field>
      <field type="uint8_t" name="address">Bus address.</field>
      <field type="char[40]" name="busname">Name of device on bus (for SPI).</field>
      <field type="uint8_t" name="regstart">First register to write.</field>
      <field type="uint8_t" name="count">Count of registers to write.</field>
      <field type="uint8_t[128]" name="data">Write data.</field>
      <extensions/>
      <field type="uint8_t" name="bank">Bank number.</field>
    </message>
    <message id="11003" name="DEVICE_OP_WRITE_REPLY">
      <description>Write registers reply.</description>
      <field type="uint32_t" name="request_id">Request ID - copied from request.</field>
      <field type="uint8_t" name="result">0 for success, anything else is failure code.</field>
    </message>
    <message id="11004" name="SECURE_COMMAND">
      <description>Send a secure command. Data should be signed with a private key corresponding with a public key known to the recipient. Signature should be over the concatenation of the sequence number (little-endian format), the operation (little-endian format) the data and the session key. For SECURE_COMMAND_GET_SESSION_KEY the session key should be zero length. The data array consists of the data followed by the signature. The sum of the data_length and the sig_length cannot be more than 220. The format of the data is command specific.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint32_t" name="sequence">Sequence ID for tagging reply.</field>
      <field type="uint32_t" name="operation" enum="SECURE_COMMAND_OP">Operation being requested.</field>
      <field type="uint8_t" name="data_length">Data length.</field>
      <field type="uint8_t" name="sig_length">Signature length.</field>
      <field type="uint8_t[220]" name="data">Signed data.</field>
    </message>
    <message id="11005" name="SECURE_COMMAND_REPLY">
      <description>Reply from secure command.</description>
      <field type="uint32_t" name="sequence">Sequence ID from request.</field>
      <field type="uint32_t" name="operation" enum="SECURE_COMMAND_OP">Operation that was requested.</field>
      <field type="uint8_t" name="result" enum="MAV_RESULT">Result of command.</field>
      <field type="uint8_t" name="data_length">Data length.</field>
      <field type="uint8_t[220]" name="data">Reply data.</field>
    </message>
    <!-- realtime Adaptive Controller tuning message -->
    <message id="11010" name="ADAP_TUNING">
      <description>Adaptive Controller tuning information.</description>
      <field type="uint8_t" name="axis" enum="PID_TUNING_AXIS" instance="true">Axis.</field>
      <field type="float" name="desired" units="deg/s">Desired rate.</field>
      <field type="float" name="achieved" units="deg/s">Achieved rate.</field>
      <field type="float" name="error">Error between model and vehicle.</field>
      <field type="float" name="theta">Theta estimated state predictor.</field>
      <field type="float" name="omega">Omega estimated state predictor.</field>
      <field type="float" name="sigma">Sigma estimated state predictor.</field>
      <field type="float" name="theta_dot">Theta derivative.</field>
      <field type="float" name="omega_dot">Omega derivative.</field>
      <field type="float" name="sigma_dot">Sigma derivative.</field>
      <field type="float" name="f">Projection operator value.</field>
      <field type="float" name="f_dot">Projection operator derivative.</field>
      <field type="float" name="u">u adaptive controlled output command.</field>
    </message>
    <!-- camera vision based attitude and position delta message -->
    <message id="11011" name="VISION_POSITION_DELTA">
      <description>Camera vision based attitude and position deltas.</description>
      <field name="time_usec" type="uint64_t" units="us">Timestamp (synced to UNIX time or since system boot).</field>
      <field name="time_delta_usec" type="uint64_t" units="us">Time since the last reported camera frame.</field>
      <field type="float[3]" name="angle_delta" units="rad">Defines a rotation vector [roll, pitch, yaw] to the current MAV_FRAME_BODY_FRD from the previous MAV_FRAME_BODY_FRD.</field>
      <field type="float[3]" name="position_delta" units="m">Change in position to the current MAV_FRAME_BODY_FRD from the previous FRAME_BODY_FRD rotated to the current MAV_FRAME_BODY_FRD.</field>
      <field type="float" name="confidence" units="%">Normalised confidence value from 0 to 100.</field>
    </message>
    <!-- Angle of Attack and Side Slip Angle message -->
    <message id="11020" name="AOA_SSA">
      <description>Angle of Attack and Side Slip Angle.</description>
      <field type="uint64_t" name="time_usec" units="us">Timestamp (since boot or Unix epoch).</field>
      <field name="AOA" type="float" units="deg">Angle of Attack.</field>
      <field name="SSA" type="float" units="deg">Side Slip Angle.</field>
    </message>
    <message id="11030" name="ESC_TELEMETRY_1_TO_4">
      <description>ESC Telemetry Data for ESCs 1 to 4, matching data sent by BLHeli ESCs.</description>
      <field type="uint8_t[4]" name="temperature" units="degC">Temperature.</field>
      <field type="uint16_t[4]" name="voltage" units="cV">Voltage.</field>
      <field type="uint16_t[4]" name="current" units="cA">Current.</field>
      <field type="uint16_t[4]" name="totalcurrent" units="mAh">Total current.</field>
      <field type="uint16_t[4]" name="rpm" units="rpm">RPM (eRPM).</field>
      <field type="uint16_t[4]" name="count">count of telemetry packets received (wraps at 65535).</field>
    </message>
    <message id="11031" name="ESC_TELEMETRY_5_TO_8">
      <description>ESC Telemetry Data for ESCs 5 to 8, matching data sent by BLHeli ESCs.</description>
      <field type="uint8_t[4]" name="temperature" units="degC">Temperature.</field>
      <field type="uint16_t[4]" name="voltage" units="cV">Voltage.</field>
      <field type="uint16_t[4]" name="current" units="cA">Current.</field>
      <field type="uint16_t[4]" name="totalcurrent" units="mAh">Total current.</field>
      <field type="uint16_t[4]" name="rpm" units="rpm">RPM (eRPM).</field>
      <field type="uint16_t[4]" name="count">count of telemetry packets received (wraps at 65535).</field>
    </message>
    <message id="11032" name="ESC_TELEMETRY_9_TO_12">
      <description>ESC Telemetry Data for ESCs 9 to 12, matching data sent by BLHeli ESCs.</description>
      <field type="uint8_t[4]" name="temperature" units="degC">Temperature.</field>
      <field type="uint16_t[4]" name="voltage" units="cV">Voltage.</field>
      <field type="uint16_t[4]" name="current" units="cA">Current.</field>
      <field type="uint16_t[4]" name="totalcurrent" units="mAh">Total current.</field>
      <field type="uint16_t[4]" name="rpm" units="rpm">RPM (eRPM).</field>
      <field type="uint16_t[4]" name="count">count of telemetry packets received (wraps at 65535).</field>
    </message>
    <message id="11033" name="OSD_PARAM_CONFIG">
      <description>Configure an OSD parameter slot.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint32_t" name="request_id">Request ID - copied to reply.</field>
      <field type="uint8_t" name="osd_screen">OSD parameter screen index.</field>
      <field type="uint8_t" name="osd_index">OSD parameter display index.</field>
      <field type="char[16]" name="param_id">Onboard parameter id, terminated by NULL if the length is less than 16 human-readable chars and WITHOUT null termination (NULL) byte if the length is exactly 16 chars - applications have to provide 16+1 bytes storage if the ID is stored as string</field>
      <field type="uint8_t" name="config_type" enum="OSD_PARAM_CONFIG_TYPE">Config type.</field>
      <field type="float" name="min_value">OSD parameter minimum value.</field>
      <field type="float" name="max_value">OSD parameter maximum value.</field>
      <field type="float" name="increment">OSD parameter increment.</field>
    </message>
    <message id="11034" name="OSD_PARAM_CONFIG_REPLY">
      <description>Configure OSD parameter reply.</description>
      <field type="uint32_t" name="request_id">Request ID - copied from request.</field>
      <field type="uint8_t" name="result" enum="OSD_PARAM_CONFIG_ERROR">Config error type.</field>
    </message>
    <message id="11035" name="OSD_PARAM_SHOW_CONFIG">
      <description>Read a configured an OSD parameter slot.</description>
      <field type="uint8_t" name="target_system">System ID.</field>
      <field type="uint8_t" name="target_component">Component ID.</field>
      <field type="uint32_t" name="request_id">Request ID - copied to reply.</field>
      <field type="uint8_t" name="osd_screen">OSD parameter screen index.</field>
      <field type="uint8_t" name="osd_index">OSD parameter display index.</field>
    </message>
    <message id="11036" name="OSD_PARAM_SHOW_CONFIG_REPLY">
      <description>Read configured OSD parameter reply.</description>
      <field type="uint32_t" name="request_id">Request ID - copied from request.</field>
      <field type="uint8_t" name="result" enum="OSD_PARAM_CONFIG_ERROR">Config error type.</field>
      <field type="char[16]" name="param_id">Onboard parameter id, terminated by NULL if the length is less than 16 human-readable chars and WITHOUT null termination (NULL) byte if the length is exactly 16 chars - applications have to provide 16+1 bytes storage if the ID is stored as string</field>
      <field type="uint8_t" name="config_type" enum="OSD_PARAM_CONFIG_TYPE">Config type.</field>
      <field type="float" name="min_value">OSD parameter minimum value.</field>
      <field type="float" name="max_value">OSD parameter maximum value.</field>
      <field type="float" name="increment">OSD parameter increment.</field>
    </message>
    <message id="11037" name="OBSTACLE_DISTANCE_3D">
      <!-- This message is work-in-progress and it can therefore change, and should NOT be used in stable production environments -->
      <description>Obstacle located as a 3D vector.</description>
      <field type="uint32_t" name="time_boot_ms" units="ms">Timestamp (time since system boot).</field>
      <field type="uint8_t" name="sensor_type" enum="MAV_DISTANCE_SENSOR">Class id of the distance sensor type.</field>
      <field type="uint8_t" name="frame" enum="MAV_FRAME">Coordinate frame of reference.</field>
      <field type="uint16_t" name="obstacle_id" instance="true"> Unique ID given to each obstacle so that its movement can be tracked. Use UINT16_MAX if object ID is unknown or cannot be determined.</field>
      <field type="float" name="x" units="m"> X position of the obstacle.</field>
      <field type="float" name="y" units="m"> Y position of the obstacle.</field>
      <field type="float" name="z" units="m"> Z position of the obstacle.</field>
      <field type="float" name="min_distance" units="m">Minimum distance the sensor can measure.</field>
      <field type="float" name="max_distance" units="m">Maximum distance the sensor can measure.</field>
    </message>
    <message id="11038" name="WATER_DEPTH">
      <description>Water depth</description>
      <field type="uint32_t" name="time_boot_ms" units="ms">Timestamp (time since system boot)</field>
      <field type="uint8_t" name="id" instance="true">Onboard ID of the sensor</field>
      <field type="uint8_t" name="healthy">Sensor data healthy (0=unhealthy, 1=healthy)</field>
      <field type="int32_t" name="lat" units="degE7">Latitude</field>
      <field type="int32_t" name="lng" units="degE7">Longitude</field>
      <field type="float" name="alt" units="m">Altitude (MSL) of vehicle</field>
      <field type="float" name="roll" units="rad">Roll angle</field>
      <field type="float" name="pitch" units="rad">Pitch angle</field>
      <field type="float" name="yaw" units="rad">Yaw angle</field>
      <field type="float" name="distance" units="m">Distance (uncorrected)</field>
      <field type="float" name="temperature" units="degC">Water temperature</field>
    </message>
    <message id="11039" name="MCU_STATUS">
      <description>The MCU status, giving MCU temperature and voltage. The min and max voltages are to allow for detecting power supply instability.</description>
      <field type="uint8_t" name="id" instance="true">MCU instance</field>
      <field type="int16_t" name="MCU_temperature" units="cdegC">MCU Internal temperature</field>
      <field type="uint16_t" name="MCU_voltage" units="mV">MCU voltage</field>
      <field type="uint16_t" name="MCU_voltage_min" units="mV">MCU voltage minimum</field>
      <field type="uint16_t" name="MCU_voltage_max" units="mV">MCU voltage maximum</field>
    </message>
    <message id="11040" name="ESC_TELEMETRY_13_TO_16">
      <description>ESC Telemetry Data for ESCs 13 to 16, matching data sent by BLHeli ESCs.</description>
      <field type="uint8_t[4]" name="temperature" units="degC">Temperature.</field>
      <field type="uint16_t[4]" name="voltage" units="cV">Voltage.</field>
      <field type="uint16_t[4]" name="current" units="cA">Current.</field>
      <field type="uint16_t[4]" name="totalcurrent" units="mAh">Total current.</field>
      <field type="uint16_t[4]" name="rpm" units="rpm">RPM (eRPM).</field>
      <field type="uint16_t[4]" name="count">count of telemetry packets received (wraps at 65535).</field>
    </message>
    <message id="11041" name="ESC_TELEMETRY_17_TO_20">
      <description>ESC Telemetry Data for ESCs 17 to 20, matching data sent by BLHeli ESCs.</description>
      <field type="uint8_t[4]" name="temperature" units="degC">Temperature.</field>
      <field type="uint16_t[4]" name="voltage" units="cV">Voltage.</field>
      <field type="uint16_t[4]" name="current" units="cA">Current.</field>
      <field type="uint16_t[4]" name="totalcurrent" units="mAh">Total current.</field>
      <field type="uint16_t[4]" name="rpm" units="rpm">RPM (eRPM).</field>
      <field type="uint16_t[4]" name="count">count of telemetry packets received (wraps at 65535).</field>
    </message>
    <message id="11042" name="ESC_TELEMETRY_21_TO_24">
      <description>ESC Telemetry Data for ESCs 21 to 24, matching data sent by BLHeli ESCs.</description>
      <field type="uint8_t[4]" name="temperature" units="degC">Temperature.</field>
      <field type="uint16_t[4]" name="voltage" units="cV">Voltage.</field>
      <field type="uint16_t[4]" name="current" units="cA">Current.</field>
      <field type="uint16_t[4]" name="totalcurrent" units="mAh">Total current.</field>
      <field type="uint16_t[4]" name="rpm" units="rpm">RPM (eRPM).</field>
      <field type="uint16_t[4]" name="count">count of telemetry packets received (wraps at 65535).</field>
    </message>
    <message id="11043" name="ESC_TELEMETRY_25_TO_28">
      <description>ESC Telemetry Data for ESCs 25 to 28, matching data sent by BLHeli ESCs.</description>
      <field type="uint8_t[4]" name="temperature" units="degC">Temperature.</field>
      <field type="uint16_t[4]" name="voltage" units="cV">Voltage.</field>
      <field type="uint16_t[4]" name="current" units="cA">Current.</field>
      <field type="uint16_t[4]" name="totalcurrent" units="mAh">Total current.</field>
      <field type="uint16_t[4]" name="rpm" units="rpm">RPM (eRPM).</field>
      <field type="uint16_t[4]" name="count">count of telemetry packets received (wraps at 65535).</field>
    </message>
    <message id="11044" name="ESC_TELEMETRY_29_TO_32">
      <description>ESC Telemetry Data for ESCs 29 to 32, matching data sent by BLHeli ESCs.</description>
      <field type="uint8_t[4]" name="temperature" units="degC">Temperature.</field>
      <field type="uint16_t[4]" name="voltage" units="cV">Voltage.</field>
      <field type="uint16_t[4]" name="current" units="cA">Current.</field>
      <field type="uint16_t[4]" name="totalcurrent" units="mAh">Total current.</field>
      <field type="uint16_t[4]" name="rpm" units="rpm">RPM (eRPM).</field>
      <field type="uint16_t[4]" name="count">count of telemetry packets received (wraps at 65535).</field>
    </message>
    <message id="11060" name="NAMED_VALUE_STRING">
      <description>Send a key-value pair as string. The use of this message is discouraged for normal packets, but a quite efficient way for testing new messages and getting experimental debug output.</description>
      <field type="uint32_t" name="time_boot_ms" units="ms">Timestamp (time since system boot).</field>
      <field type="char[10]" name="name" instance="true">Name of the debug variable</field>
      <field type="char[64]" name="value">Value of the debug variable</field>
    </message>
  </messages>
</mavlink>
