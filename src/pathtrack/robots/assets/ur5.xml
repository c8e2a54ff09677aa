<!--
  Universal Robots UR5 (CB3), written by hand from the published standard DH table
  (Universal Robots, "DH Parameters for calculations of kinematics and dynamics"):

    joint  a (m)     d (m)     alpha
    1      0         0.089159  pi/2
    2     -0.425     0         0
    3     -0.39225   0         0
    4      0         0.10915   pi/2
    5      0         0.09465  -pi/2
    6      0         0.0823    0

  Convention: body B_i rotates with joint i about its local z axis and is placed in B_(i-1) at
  pos (a_(i-1), 0, d_(i-1)) with rotation Rx(alpha_(i-1)), i.e. at DH frame {i-1}. Link i's
  centre of mass is (a_i, 0, d_i) + Rx(alpha_i) c_i, with c_i the published centre of mass in
  DH frame {i}. The site "end_effector" is DH frame {6} (the tool flange), position and
  orientation. The base sits at the world origin.

  Masses and centres of mass: Universal Robots' ROS 2 description
  (config/ur5/physical_parameters.yaml). UR publishes NO inertia tensors: each link's inertia
  is APPROXIMATED as a solid cylinder of the link's mass about its centre of mass
  (radius r, length L and axis noted per link).

  Limits (published): position +-2 pi on every joint, torque 150/150/150/28/28/28 N m
  (the motors' ctrlrange). Velocity pi rad/s on every joint is NOT enforced by MuJoCo; it
  lives in the RobotSpec and the joint references clamp to it.

  Not published, chosen here: joint armature (reflected motor-rotor inertia through the
  ~100:1 harmonic drives, i.e. rotor inertias of ~2e-5 and ~5e-6 kg m^2) 0.2 kg m^2 on the
  three big joints and 0.05 kg m^2 on the wrists, and small viscous damping. The armature is
  what keeps an explicit PID stable at the 2 ms step on light links (wrist 3 alone has
  1.3e-4 kg m^2 about its axis) while the 5 kg payload multiplies the inertia the outer joints
  see by up to 4: the PID's derivative term is applied once per step, and it over-corrects
  (rings at the step rate) when dt * kd exceeds about twice the joint's effective inertia.

  Geometry: primitive capsules/cylinders from joint to joint, with the real arm's lateral
  offsets (shoulder 0.13585 m, elbow -0.1197 m along the parallel axes) so that the
  collision envelope looks like a UR5. Robot geoms: contype 1, conaffinity 0 (links never
  collide with each other, only with obstacles, which get contype 0, conaffinity 1).
-->
<mujoco model="ur5">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.002" integrator="implicitfast" gravity="0 0 -9.81"/>

  <default>
    <joint type="hinge" axis="0 0 1" limited="true" range="-6.283185307179586 6.283185307179586"/>
    <geom contype="1" conaffinity="0" rgba="0.6 0.65 0.7 1"/>
    <motor ctrllimited="true" gear="1"/>
    <default class="big_joint">
      <joint armature="0.2" damping="0.5"/>
    </default>
    <default class="wrist_joint">
      <joint armature="0.05" damping="0.1"/>
    </default>
  </default>

  <worldbody>
    <light name="top" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.05" contype="0" conaffinity="0" rgba="0.85 0.85 0.85 1"/>
    <geom name="base" type="cylinder" fromto="0 0 0 0 0 0.04" size="0.075" rgba="0.3 0.3 0.3 1"/>

    <!-- B_1 at frame {0} (world origin). -->
    <body name="shoulder_link" pos="0 0 0">
      <joint name="shoulder_pan_joint" class="big_joint"/>
      <!-- c1 = (0, -0.02561, 0.00193); inertia: cylinder r 0.06, L 0.15, axis z. -->
      <inertial pos="0 -0.00193 0.063549" mass="3.7" diaginertia="0.0102675 0.0102675 0.00666"/>
      <geom name="shoulder_column" type="cylinder" fromto="0 0 0.04 0 0 0.089159" size="0.06"/>

      <!-- B_2 at frame {1}: pos (0, 0, 0.089159), Rx(pi/2). -->
      <body name="upper_arm_link" pos="0 0 0.089159" euler="1.5707963267948966 0 0">
        <joint name="shoulder_lift_joint" class="big_joint"/>
        <!-- c2 = (0.2125, 0, 0.11336); inertia: cylinder r 0.06, L 0.425, axis x. -->
        <inertial pos="-0.2125 0 0.11336" mass="8.393" diaginertia="0.0151074 0.133886 0.133886"/>
        <geom name="shoulder_housing" type="cylinder" fromto="0 0 -0.06 0 0 0.19" size="0.06"/>
        <geom name="upper_arm_tube" type="capsule" fromto="0 0 0.13585 -0.425 0 0.13585" size="0.05"/>

        <!-- B_3 at frame {2}: pos (-0.425, 0, 0), Rx(0). -->
        <body name="forearm_link" pos="-0.425 0 0">
          <joint name="elbow_joint" class="big_joint"/>
          <!-- c3 = (0.15, 0, 0.0265); inertia: cylinder r 0.05, L 0.39225, axis x. -->
          <inertial pos="-0.24225 0 0.0265" mass="2.33" diaginertia="0.0029125 0.0313307 0.0313307"/>
          <geom name="elbow_housing" type="cylinder" fromto="0 0 -0.03 0 0 0.18" size="0.05"/>
          <geom name="forearm_tube" type="capsule" fromto="0 0 0.01615 -0.39225 0 0.01615" size="0.04"/>

          <!-- B_4 at frame {3}: pos (-0.39225, 0, 0), Rx(0). -->
          <body name="wrist_1_link" pos="-0.39225 0 0">
            <joint name="wrist_1_joint" class="wrist_joint"/>
            <!-- c4 = (0, -0.0018, 0.01634); inertia: cylinder r 0.045, L 0.12, axis z. -->
            <inertial pos="0 -0.01634 0.10735" mass="1.219" diaginertia="0.00207992 0.00207992 0.00123424"/>
            <geom name="wrist_1_housing" type="cylinder" fromto="0 0 -0.02 0 0 0.14" size="0.045"/>

            <!-- B_5 at frame {4}: pos (0, 0, 0.10915), Rx(pi/2). -->
            <body name="wrist_2_link" pos="0 0 0.10915" euler="1.5707963267948966 0 0">
              <joint name="wrist_2_joint" class="wrist_joint"/>
              <!-- c5 = (0, 0.0018, 0.01634); inertia: cylinder r 0.045, L 0.12, axis z. -->
              <inertial pos="0 0.01634 0.09285" mass="1.219" diaginertia="0.00207992 0.00207992 0.00123424"/>
              <geom name="wrist_2_housing" type="cylinder" fromto="0 0 -0.045 0 0 0.09465" size="0.045"/>

              <!-- B_6 at frame {5}: pos (0, 0, 0.09465), Rx(-pi/2). -->
              <body name="wrist_3_link" pos="0 0 0.09465" euler="-1.5707963267948966 0 0">
                <joint name="wrist_3_joint" class="wrist_joint"/>
                <!-- c6 = (0, 0, -0.001159); inertia: cylinder r 0.0375, L 0.05, axis z. -->
                <inertial pos="0 0 0.081141" mass="0.1879" diaginertia="0.000105204 0.000105204 0.000132117"/>
                <geom name="wrist_3_housing" type="cylinder" fromto="0 0 -0.045 0 0 0.0823" size="0.0375"/>

                <!-- Frame {6}, the tool flange: pos (0, 0, 0.0823), Rx(0). -->
                <site name="end_effector" pos="0 0 0.0823" size="0.01" rgba="1 0.6 0 1"/>

                <!-- Payload at the flange, COM 0.05 m beyond it along the flange z axis;
                     mass set at run time by pathtrack.robots.set_payload. -->
                <body name="payload" pos="0 0 0.0823">
                  <inertial pos="0 0 0.05" mass="1e-06" diaginertia="6.4e-10 6.4e-10 6.4e-10"/>
                  <geom name="payload_visual" type="sphere" pos="0 0 0.05" size="0.04" contype="0" conaffinity="0" rgba="0.9 0.75 0.1 0.6"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="shoulder_pan_joint" joint="shoulder_pan_joint" ctrlrange="-150 150"/>
    <motor name="shoulder_lift_joint" joint="shoulder_lift_joint" ctrlrange="-150 150"/>
    <motor name="elbow_joint" joint="elbow_joint" ctrlrange="-150 150"/>
    <motor name="wrist_1_joint" joint="wrist_1_joint" ctrlrange="-28 28"/>
    <motor name="wrist_2_joint" joint="wrist_2_joint" ctrlrange="-28 28"/>
    <motor name="wrist_3_joint" joint="wrist_3_joint" ctrlrange="-28 28"/>
  </actuator>
</mujoco>
