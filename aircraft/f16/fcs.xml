<?xml version="1.0"?>
<!--
  flightsim flight control system for the F-16 (the project's own; replaces the stock
  fly-by-wire). Composed at load time with the airframe of the F-16 shipped in the jsbsim
  package by flightsim/compose.py; nothing of the stock FCS is used.

  Per surface:  fcs/cmd/<s>-<unit>  (written by flightsim, physical units)
                + the stock normalised pilot command x full deflection (0 in flight; only
                  jsbsim's FGLinearization perturbs it, so its B can be compared)
            ->  position clip  (thesis Table 5.11 with ERRATA)
            ->  actuator: rate limit (Table 5.11, per second), no lag, position clip
                output fcs/actuator/<s>-<unit>  (where the surface is)
            ->  x fcs/effectiveness/<s>  (1.0 healthy; a loss of effectiveness f is 1 + f)
            ->  the deflection the aerodynamics (or the engine) sees.
  Held fixed so the plant is smooth about trim: leading-edge flap 0 rad, trailing-edge
  flaperon mix 0 rad, speedbrake 0 rad, gear up (position 0).
  tests/test_aircraft.py checks these limits against flightsim/limits.py.
-->
<flight_control name="flightsim direct-surface FCS">

  <!-- interface properties: commands (physical units) and effectiveness gains -->
  <property value="0.5">fcs/cmd/throttle-norm</property>
  <property value="0.0">fcs/cmd/elevator-rad</property>
  <property value="0.0">fcs/cmd/aileron-rad</property>
  <property value="0.0">fcs/cmd/rudder-rad</property>
  <property value="1.0">fcs/effectiveness/throttle</property>
  <property value="1.0">fcs/effectiveness/elevator</property>
  <property value="1.0">fcs/effectiveness/aileron</property>
  <property value="1.0">fcs/effectiveness/rudder</property>

  <channel name="Throttle">
    <!-- throttle, 0 idle .. 1 military power: 0.0 .. 1.0 norm, 0.8 norm/s -->
    <fcs_function name="fcs/cmd-clipped/throttle-norm">
      <function>
        <sum>
          <property>fcs/cmd/throttle-norm</property>
          <product> <value>1.0</value> <property>fcs/throttle-cmd-norm</property> </product>
        </sum>
      </function>
      <clipto> <min>0.0</min> <max>1.0</max> </clipto>
    </fcs_function>
    <actuator name="fcs/actuator/throttle-norm">
      <input>fcs/cmd-clipped/throttle-norm</input>
      <rate_limit>0.8</rate_limit>
      <clipto> <min>0.0</min> <max>1.0</max> </clipto>
    </actuator>
    <fcs_function name="fcs/effective/throttle-norm">
      <function>
        <product>
          <property>fcs/actuator/throttle-norm</property>
          <property>fcs/effectiveness/throttle</property>
        </product>
      </function>
      <output>fcs/throttle-pos-norm</output>
    </fcs_function>
  </channel>

  <channel name="Elevator">
    <!-- symmetric horizontal tail: -0.4363 .. 0.4363 rad, 1.04 rad/s -->
    <fcs_function name="fcs/cmd-clipped/elevator-rad">
      <function>
        <sum>
          <property>fcs/cmd/elevator-rad</property>
          <product> <value>0.4363</value> <property>fcs/elevator-cmd-norm</property> </product>
        </sum>
      </function>
      <clipto> <min>-0.4363</min> <max>0.4363</max> </clipto>
    </fcs_function>
    <actuator name="fcs/actuator/elevator-rad">
      <input>fcs/cmd-clipped/elevator-rad</input>
      <rate_limit>1.04</rate_limit>
      <clipto> <min>-0.4363</min> <max>0.4363</max> </clipto>
    </actuator>
    <fcs_function name="fcs/effective/elevator-rad">
      <function>
        <product>
          <property>fcs/actuator/elevator-rad</property>
          <property>fcs/effectiveness/elevator</property>
        </product>
      </function>
      <output>fcs/elevator-pos-rad</output>
    </fcs_function>
  </channel>

  <channel name="Aileron">
    <!-- differential flaperon (roll): -0.3752 .. 0.3752 rad, 1.38 rad/s -->
    <fcs_function name="fcs/cmd-clipped/aileron-rad">
      <function>
        <sum>
          <property>fcs/cmd/aileron-rad</property>
          <product> <value>0.3752</value> <property>fcs/aileron-cmd-norm</property> </product>
        </sum>
      </function>
      <clipto> <min>-0.3752</min> <max>0.3752</max> </clipto>
    </fcs_function>
    <actuator name="fcs/actuator/aileron-rad">
      <input>fcs/cmd-clipped/aileron-rad</input>
      <rate_limit>1.38</rate_limit>
      <clipto> <min>-0.3752</min> <max>0.3752</max> </clipto>
    </actuator>
    <fcs_function name="fcs/effective/aileron-rad">
      <function>
        <product>
          <property>fcs/actuator/aileron-rad</property>
          <property>fcs/effectiveness/aileron</property>
        </product>
      </function>
      <output>fcs/aileron-pos-rad</output>
    </fcs_function>
  </channel>

  <channel name="Rudder">
    <!-- rudder: -0.4363 .. 0.4363 rad, 2.08 rad/s -->
    <fcs_function name="fcs/cmd-clipped/rudder-rad">
      <function>
        <sum>
          <property>fcs/cmd/rudder-rad</property>
          <product> <value>0.4363</value> <property>fcs/rudder-cmd-norm</property> </product>
        </sum>
      </function>
      <clipto> <min>-0.4363</min> <max>0.4363</max> </clipto>
    </fcs_function>
    <actuator name="fcs/actuator/rudder-rad">
      <input>fcs/cmd-clipped/rudder-rad</input>
      <rate_limit>2.08</rate_limit>
      <clipto> <min>-0.4363</min> <max>0.4363</max> </clipto>
    </actuator>
    <fcs_function name="fcs/effective/rudder-rad">
      <function>
        <product>
          <property>fcs/actuator/rudder-rad</property>
          <property>fcs/effectiveness/rudder</property>
        </product>
      </function>
      <output>fcs/rudder-pos-rad</output>
    </fcs_function>
  </channel>

  <channel name="Fixed surfaces">
    <switch name="fcs/fixed/lef">
      <default value="0.0"/>
      <output>fcs/lef-pos-rad</output>
    </switch>
    <switch name="fcs/fixed/flaperon-mix">
      <default value="0.0"/>
      <output>fcs/flaperon-mix-rad</output>
    </switch>
    <switch name="fcs/fixed/speedbrake">
      <default value="0.0"/>
      <output>fcs/speedbrake-pos-rad</output>
    </switch>
    <switch name="fcs/fixed/gear">
      <default value="0.0"/>
      <output>gear/gear-pos-norm</output>
    </switch>
  </channel>

</flight_control>
