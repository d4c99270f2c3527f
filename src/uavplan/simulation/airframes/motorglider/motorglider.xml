<?xml version="1.0"?>
<!--
  uavplan's motorglider: a fixed-wing survey UAV written for the flight check (docs/missions.md,
  "The aircraft"), not a model of any one aircraft.

  Why this airframe: the competition's fields span 0 to 10 km of height, and the paper's turning
  radius of 200 m asks for about 45 m/s of true airspeed. JSBSim's bundled light aircraft do
  not fly there (the c172x's piston engine has little power left at 5 km and none to climb at
  10 km). A motorglider does: a long, lightly loaded wing flies 45 m/s true at 10 km (CL 0.67,
  well below its 1.5), an electric motor keeps its power at any height, and spoilers let it
  descend at 10 degrees without gaining speed.

  Numbers, SI: mass 350 kg; wing 12 m2, span 16 m (aspect ratio 21.3), mean chord 0.75 m;
  CL = 0.35 + 5.2 alpha (stall at about 12.5 degrees, CL 1.5); CD = 0.018 + 0.0176 CL^2 (Oswald
  0.85) + 0.10 with the spoilers out; static margin and damping of a sailplane (Cm_alpha -1.0,
  Cm_q -14, Cl_p -0.55, Cn_beta 0.07, Cn_r -0.07); two 25 kW motors on the wing, each
  with an idealised 1.8 m propeller (80 % efficient over its working range), turning opposite ways. At 45 m/s it climbs about 10 degrees at sea
  level and 12 at 10 km, glides 4.7 and 2.2 degrees with the spoilers in, and descends 10
  degrees or more at 10 km with them out.

  The aerodynamic reference point is the centre of gravity, so the moment coefficients are the
  moments about it. Stability axes for lift, drag and side force; body axes for the moments.
-->
<fdm_config name="uavplan motorglider" version="2.0" release="BETA"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:noNamespaceSchemaLocation="http://jsbsim.sourceforge.net/JSBSim.xsd">

  <fileheader>
    <author> uavplan </author>
    <filecreationdate> 2026-12-23 </filecreationdate>
    <version> 1 </version>
    <description> A 350 kg electric motorglider UAV for uavplan's flight check (0 to 10 km). </description>
  </fileheader>

  <metrics>
    <wingarea unit="M2"> 12.0 </wingarea>
    <wingspan unit="M"> 16.0 </wingspan>
    <chord unit="M"> 0.75 </chord>
    <htailarea unit="M2"> 1.9 </htailarea>
    <htailarm unit="M"> 4.6 </htailarm>
    <vtailarea unit="M2"> 1.2 </vtailarea>
    <vtailarm unit="M"> 4.6 </vtailarm>
    <location name="AERORP" unit="M"> <x> 2.0 </x> <y> 0.0 </y> <z> 0.0 </z> </location>
    <location name="EYEPOINT" unit="M"> <x> 1.0 </x> <y> 0.0 </y> <z> 0.3 </z> </location>
    <location name="VRP" unit="M"> <x> 0.0 </x> <y> 0.0 </y> <z> 0.0 </z> </location>
  </metrics>

  <mass_balance>
    <ixx unit="KG*M2"> 2900.0 </ixx>
    <iyy unit="KG*M2"> 900.0 </iyy>
    <izz unit="KG*M2"> 3700.0 </izz>
    <emptywt unit="KG"> 350.0 </emptywt>
    <location name="CG" unit="M"> <x> 2.0 </x> <y> 0.0 </y> <z> 0.0 </z> </location>
  </mass_balance>

  <ground_reactions>
    <contact type="BOGEY" name="NOSE">
      <location unit="M"> <x> 0.6 </x> <y> 0.0 </y> <z> -0.6 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.02 </rolling_friction>
      <spring_coeff unit="N/M"> 20000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 4000 </damping_coeff>
      <max_steer unit="DEG"> 10 </max_steer>
      <brake_group> NONE </brake_group>
      <retractable> 0 </retractable>
    </contact>
    <contact type="BOGEY" name="LEFT_MAIN">
      <location unit="M"> <x> 2.2 </x> <y> -0.8 </y> <z> -0.6 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.02 </rolling_friction>
      <spring_coeff unit="N/M"> 40000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 8000 </damping_coeff>
      <max_steer unit="DEG"> 0 </max_steer>
      <brake_group> LEFT </brake_group>
      <retractable> 0 </retractable>
    </contact>
    <contact type="BOGEY" name="RIGHT_MAIN">
      <location unit="M"> <x> 2.2 </x> <y> 0.8 </y> <z> -0.6 </z> </location>
      <static_friction> 0.8 </static_friction>
      <dynamic_friction> 0.5 </dynamic_friction>
      <rolling_friction> 0.02 </rolling_friction>
      <spring_coeff unit="N/M"> 40000 </spring_coeff>
      <damping_coeff unit="N/M/SEC"> 8000 </damping_coeff>
      <max_steer unit="DEG"> 0 </max_steer>
      <brake_group> RIGHT </brake_group>
      <retractable> 0 </retractable>
    </contact>
  </ground_reactions>

  <propulsion>
    <!-- Two motors on the wing, their propellers turning opposite ways: their torques cancel. -->
    <engine file="uavplan_electric_25kw">
      <thruster file="uavplan_propeller_1800mm">
        <location unit="M"> <x> 1.6 </x> <y> -1.6 </y> <z> 0.0 </z> </location>
        <orient unit="DEG"> <roll> 0.0 </roll> <pitch> 0.0 </pitch> <yaw> 0.0 </yaw> </orient>
        <sense> 1 </sense>
        <p_factor> 0.0 </p_factor>
      </thruster>
    </engine>
    <engine file="uavplan_electric_25kw">
      <thruster file="uavplan_propeller_1800mm">
        <location unit="M"> <x> 1.6 </x> <y> 1.6 </y> <z> 0.0 </z> </location>
        <orient unit="DEG"> <roll> 0.0 </roll> <pitch> 0.0 </pitch> <yaw> 0.0 </yaw> </orient>
        <sense> -1 </sense>
        <p_factor> 0.0 </p_factor>
      </thruster>
    </engine>
  </propulsion>

  <flight_control name="uavplan motorglider">
    <channel name="Pitch">
      <summer name="fcs/pitch-trim-sum">
        <input> fcs/elevator-cmd-norm </input>
        <input> fcs/pitch-trim-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <aerosurface_scale name="fcs/elevator-control">
        <input> fcs/pitch-trim-sum </input>
        <range> <min> -0.35 </min> <max> 0.35 </max> </range>
        <output> fcs/elevator-pos-rad </output>
      </aerosurface_scale>
    </channel>
    <channel name="Roll">
      <summer name="fcs/roll-trim-sum">
        <input> fcs/aileron-cmd-norm </input>
        <input> fcs/roll-trim-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <aerosurface_scale name="fcs/aileron-control">
        <input> fcs/roll-trim-sum </input>
        <range> <min> -0.3 </min> <max> 0.3 </max> </range>
        <output> fcs/left-aileron-pos-rad </output>
      </aerosurface_scale>
    </channel>
    <channel name="Yaw">
      <summer name="fcs/rudder-command-sum">
        <input> fcs/rudder-cmd-norm </input>
        <input> fcs/yaw-trim-cmd-norm </input>
        <clipto> <min> -1 </min> <max> 1 </max> </clipto>
      </summer>
      <aerosurface_scale name="fcs/rudder-control">
        <input> fcs/rudder-command-sum </input>
        <range> <min> -0.35 </min> <max> 0.35 </max> </range>
        <output> fcs/rudder-pos-rad </output>
      </aerosurface_scale>
    </channel>
    <channel name="Spoilers">
      <kinematic name="fcs/speedbrake-control">
        <input> fcs/speedbrake-cmd-norm </input>
        <traverse>
          <setting> <position> 0 </position> <time> 0 </time> </setting>
          <setting> <position> 1 </position> <time> 1.5 </time> </setting>
        </traverse>
        <output> fcs/speedbrake-pos-norm </output>
      </kinematic>
    </channel>
  </flight_control>

  <aerodynamics>
    <axis name="LIFT">
      <function name="aero/force/lift_alpha">
        <description> Lift against the angle of attack, stalling at about 12.5 degrees </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <table>
            <independentVar lookup="row"> aero/alpha-rad </independentVar>
            <tableData>
              -0.30  -0.90
              -0.20  -0.69
               0.00   0.35
               0.22   1.49
               0.26   1.45
               0.35   1.10
               0.60   0.80
               1.57   0.00
            </tableData>
          </table>
        </product>
      </function>
      <function name="aero/force/lift_elevator">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> fcs/elevator-pos-rad </property>
          <value> 0.40 </value>
        </product>
      </function>
      <function name="aero/force/lift_pitch_rate">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> aero/ci2vel </property>
          <property> velocities/q-aero-rad_sec </property>
          <value> 6.0 </value>
        </product>
      </function>
    </axis>

    <axis name="DRAG">
      <function name="aero/force/drag_basic">
        <description> Zero-lift drag </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <value> 0.018 </value>
        </product>
      </function>
      <function name="aero/force/drag_induced">
        <description> Induced drag, K CL^2 with an Oswald factor of 0.85 </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> aero/cl-squared </property>
          <value> 0.0176 </value>
        </product>
      </function>
      <function name="aero/force/drag_stall">
        <description> The drag of a stalled wing </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <table>
            <independentVar lookup="row"> aero/alpha-rad </independentVar>
            <tableData>
              -0.30  0.10
              -0.20  0.00
               0.22  0.00
               0.35  0.12
               1.57  1.20
            </tableData>
          </table>
        </product>
      </function>
      <function name="aero/force/drag_beta">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> aero/beta-rad </property>
          <property> aero/beta-rad </property>
          <value> 0.30 </value>
        </product>
      </function>
      <function name="aero/force/drag_spoilers">
        <description> Spoilers out: 0.10 of drag coefficient at full deflection </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> fcs/speedbrake-pos-norm </property>
          <value> 0.10 </value>
        </product>
      </function>
      <function name="aero/force/drag_elevator">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <abs> <property> fcs/elevator-pos-rad </property> </abs>
          <value> 0.02 </value>
        </product>
      </function>
    </axis>

    <axis name="SIDE">
      <function name="aero/force/side_beta">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> aero/beta-rad </property>
          <value> -0.35 </value>
        </product>
      </function>
      <function name="aero/force/side_rudder">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> fcs/rudder-pos-rad </property>
          <value> 0.12 </value>
        </product>
      </function>
    </axis>

    <axis name="ROLL">
      <function name="aero/moment/roll_beta">
        <description> Dihedral effect </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> aero/beta-rad </property>
          <value> -0.05 </value>
        </product>
      </function>
      <function name="aero/moment/roll_damping">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> aero/bi2vel </property>
          <property> velocities/p-aero-rad_sec </property>
          <value> -0.55 </value>
        </product>
      </function>
      <function name="aero/moment/roll_yaw_rate">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> aero/bi2vel </property>
          <property> velocities/r-aero-rad_sec </property>
          <value> 0.12 </value>
        </product>
      </function>
      <function name="aero/moment/roll_aileron">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> fcs/left-aileron-pos-rad </property>
          <value> 0.12 </value>
        </product>
      </function>
      <function name="aero/moment/roll_rudder">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> fcs/rudder-pos-rad </property>
          <value> 0.005 </value>
        </product>
      </function>
    </axis>

    <axis name="PITCH">
      <function name="aero/moment/pitch_zero">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/cbarw-ft </property>
          <value> 0.05 </value>
        </product>
      </function>
      <function name="aero/moment/pitch_alpha">
        <description> Static stability </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/cbarw-ft </property>
          <property> aero/alpha-rad </property>
          <value> -1.0 </value>
        </product>
      </function>
      <function name="aero/moment/pitch_damping">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/cbarw-ft </property>
          <property> aero/ci2vel </property>
          <property> velocities/q-aero-rad_sec </property>
          <value> -14.0 </value>
        </product>
      </function>
      <function name="aero/moment/pitch_alpha_rate">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/cbarw-ft </property>
          <property> aero/ci2vel </property>
          <property> aero/alphadot-rad_sec </property>
          <value> -5.0 </value>
        </product>
      </function>
      <function name="aero/moment/pitch_elevator">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/cbarw-ft </property>
          <property> fcs/elevator-pos-rad </property>
          <value> -1.2 </value>
        </product>
      </function>
    </axis>

    <axis name="YAW">
      <function name="aero/moment/yaw_beta">
        <description> Weathercock stability </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> aero/beta-rad </property>
          <value> 0.07 </value>
        </product>
      </function>
      <function name="aero/moment/yaw_damping">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> aero/bi2vel </property>
          <property> velocities/r-aero-rad_sec </property>
          <value> -0.07 </value>
        </product>
      </function>
      <function name="aero/moment/yaw_roll_rate">
        <description> Adverse yaw of the roll rate </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> aero/bi2vel </property>
          <property> velocities/p-aero-rad_sec </property>
          <value> -0.02 </value>
        </product>
      </function>
      <function name="aero/moment/yaw_aileron">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> fcs/left-aileron-pos-rad </property>
          <value> -0.005 </value>
        </product>
      </function>
      <function name="aero/moment/yaw_rudder">
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> metrics/bw-ft </property>
          <property> fcs/rudder-pos-rad </property>
          <value> -0.05 </value>
        </product>
      </function>
    </axis>
  </aerodynamics>
</fdm_config>
