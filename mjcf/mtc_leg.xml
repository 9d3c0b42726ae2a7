<!--
  Lower limb of the bond-graph jump model (toe-pivot reading), in the x-z plane.

  Toe A at the origin, ankle B at x = -l1, heel C at x = -l2; z up; y is the hinge axis.
  A positive toe-hinge angle lifts the heel (plantar flexion).

  Values here are the paper's defaults (Table 1, l1 = 0.15 m, l2 = 0.20 m, 40 kg, k2 = 2600/0.0258^2
  N/m^2). mtc_mujoco.build_model rewrites every parameter-dependent value through mujoco.MjSpec
  from mtc_mujoco.Parameters, so this file is the structure, not the source of the numbers.
-->
<mujoco model="mtc_leg">
  <compiler angle="radian" autolimits="true"/>

  <!-- gravity = body_weight_N / body_mass_kg, so that only the 40 kg body weighs 400 N; the light
       foot, slot and junction bodies are gravity-compensated (the paper's graph gives them no weight). -->
  <option timestep="0.0008" integrator="implicitfast" gravity="0 0 -10"/>

  <default>
    <default class="mtc_leg">
      <geom contype="0" conaffinity="0" group="2"/>
      <site group="3" size="0.006"/>
      <default class="bone">
        <geom type="capsule" rgba="0.90 0.87 0.78 1" mass="0"/>
      </default>
      <default class="foot_plate">
        <geom type="box" rgba="0.80 0.62 0.45 1"/>
      </default>
      <default class="ground">
        <geom type="box" rgba="0.35 0.40 0.48 1" mass="0"/>
      </default>
      <default class="slider">
        <joint type="slide" damping="0" armature="0"/>
      </default>
      <default class="loop_closure">
        <!-- Near-hard: the light plate and slot carry kilonewton forces, and the default solref
             would let the loop come apart visibly. -->
        <equality solref="0.001 1" solimp="0.9999 0.9999 0.001 0.5 2"/>
      </default>
      <default class="tendon_line">
        <tendon width="0.006"/>
      </default>
      <default class="muscle">
        <general dyntype="none" gaintype="fixed" biastype="none" gainprm="1" gear="-1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- The force plate: a static ground body; its force/torque sensors read the toe's reaction. -->
    <body name="force_plate" childclass="mtc_leg">
      <geom name="force_plate_top" class="ground" size="0.06 0.05 0.01" pos="0 0 -0.016"/>
      <site name="toe_sensor" pos="0 0 0"/>

      <!-- Rigid foot plate, hinged at the toe. The paper scenario gives the hinge the force
           plate's 1e8 inertia as armature; the free scenario leaves it free. -->
      <!-- The hinge is limited to the ankle's range: 45 deg of dorsiflexion (the deepest
           counter-movement start allowed) to 0.1 rad past the 50 deg plantar-flexion limit, so a
           run stops at take-off (the limit) before the joint limit can act. The limit is stiffer
           than MuJoCo's default (which lets the 40 kg body, resting on the stop with no muscle
           force, push 0.37 rad through it). -->
      <body name="foot" pos="0 0 0" gravcomp="1">
        <joint name="toe_hinge" type="hinge" axis="0 1 0" armature="0" range="-0.785398 0.972665"
               solreflimit="0.004 1" solimplimit="0.99 0.999 0.001"/>
        <geom name="foot_plate" class="foot_plate" size="0.1 0.04 0.006" pos="-0.1 0 0" mass="0.1"/>
        <site name="toe" pos="0 0 0"/>
        <site name="ankle" pos="-0.15 0 0"/>
        <site name="heel" pos="-0.2 0 0"/>
      </body>
    </body>

    <!-- Tibia and fibula on a vertical slider, carrying the 40 kg body at the knee. The knee's
         muscle origin sits on an arm directly above the heel, so the muscle-tendon line is
         vertical at the start, as in the paper's one-dimensional graph. -->
    <body name="tibia" pos="-0.15 0 0" childclass="mtc_leg">
      <joint name="tibia_slide" class="slider" axis="0 0 1"/>
      <geom name="tibia_shaft" class="bone" size="0.018" fromto="0 0 0.02 0 0 0.42"/>
      <geom name="knee_arm" class="bone" size="0.012" fromto="0 0 0.42 -0.05 0 0.42"/>
      <geom name="body_mass" type="sphere" size="0.07" pos="0 0 0.50" mass="40" rgba="0.45 0.55 0.75 1"/>
      <site name="knee" pos="-0.05 0 0.42"/>
      <!-- Horizontal slot at the ankle: the slider carries load only along the tibia, so the ankle
           point of the plate may move sideways as the plate turns. -->
      <body name="ankle_slot" pos="0 0 0" gravcomp="1">
        <joint name="ankle_slot_x" class="slider" axis="1 0 0"/>
        <geom name="ankle_slot_pin" type="sphere" size="0.014" mass="0.5" rgba="0.6 0.6 0.6 1"/>
        <site name="ankle_tibia" pos="0 0 0"/>
      </body>
      <!-- Muscle-tendon junction: the massless node between muscle and tendon in the bond graph,
           here a light bead that slides in the plane and sits on the muscle-tendon line. It
           hangs from the tibia, so the muscle's two ends (bead and knee) share one branch of the
           kinematic tree: MuJoCo's implicit integrators keep a tendon's damping only inside the
           mass matrix's sparsity, and the Hill muscle's force-velocity damping acts between
           them. Its sliders are measured relative to the tibia. -->
      <body name="junction" pos="-0.05 0 0.268243" gravcomp="1">
        <joint name="junction_x" class="slider" axis="1 0 0"/>
        <joint name="junction_z" class="slider" axis="0 0 1"/>
        <geom name="junction_bead" type="sphere" size="0.012" mass="0.05" rgba="0.85 0.2 0.2 1"/>
        <site name="junction" pos="0 0 0"/>
      </body>
    </body>

  </worldbody>

  <equality>
    <connect name="ankle_closure" class="loop_closure" site1="ankle_tibia" site2="ankle"/>
  </equality>

  <tendon>
    <!-- Achilles tendon: quadratic, tension-only: f = -k2 (L - L0)^2 for L > L0, none below. -->
    <spatial name="achilles" class="tendon_line" stiffness="0 3906087.37 0" springlength="0 0.25"
             rgba="0.95 0.85 0.55 1">
      <site site="heel"/>
      <site site="junction"/>
    </spatial>
    <!-- Muscle: contractile element (actuator below) in parallel with its spring, k_m = 1/C. -->
    <spatial name="muscle" class="tendon_line" stiffness="10" springlength="0.151757"
             width="0.014" rgba="0.75 0.15 0.15 1">
      <site site="junction"/>
      <site site="knee"/>
    </spatial>
  </tendon>

  <actuator>
    <!-- Eq. 1 sets the contractile force directly (the paper's Se element), so this is a force
         actuator on the muscle tendon, not MuJoCo's <muscle> with its own force-length-velocity
         curves. ctrl is the tension in newtons; gear -1 makes a positive ctrl pull. ctrlrange is
         Eq. 1's span, 0 to C + |A| = 2600 N (build_spec writes it from the parameters). -->
    <general name="contractile_element" class="muscle" tendon="muscle" ctrlrange="0 2600"/>
  </actuator>

  <sensor>
    <clock name="clock"/>
    <force name="toe_force" site="toe_sensor"/>
    <torque name="toe_torque" site="toe_sensor"/>
    <tendonpos name="achilles_length" tendon="achilles"/>
    <tendonvel name="achilles_velocity" tendon="achilles"/>
    <tendonpos name="muscle_length" tendon="muscle"/>
    <actuatorfrc name="contractile_force" actuator="contractile_element"/>
    <jointpos name="foot_angle" joint="toe_hinge"/>
    <jointpos name="body_height" joint="tibia_slide"/>
    <jointvel name="body_velocity" joint="tibia_slide"/>
    <framepos name="ankle_tibia_pos" objtype="site" objname="ankle_tibia"/>
    <framepos name="ankle_foot_pos" objtype="site" objname="ankle"/>
    <!-- For the free scenario's energy bookkeeping: the muscle's rate (its work) and every
         joint's speed (kinetic energy, with the constant mass matrix of these joints). -->
    <tendonvel name="muscle_velocity" tendon="muscle"/>
    <jointvel name="foot_rate" joint="toe_hinge"/>
    <jointvel name="slot_rate" joint="ankle_slot_x"/>
    <jointvel name="junction_x_rate" joint="junction_x"/>
    <jointvel name="junction_z_rate" joint="junction_z"/>
    <!-- The positions no sensor above reads: with foot_angle and body_height every joint's, so a
         run's positions at each sample (a clip's frames) come from the sensors. -->
    <jointpos name="slot_position" joint="ankle_slot_x"/>
    <jointpos name="junction_x_position" joint="junction_x"/>
    <jointpos name="junction_z_position" joint="junction_z"/>
  </sensor>

  <keyframe>
    <!-- Plate flat, body at rest, tendon stretched to carry F(0) = 1300 N (18.24 mm), the muscle
         spring at rest; the junction already moves at the consistent tendon rate (F'(0)/(g' + k_m)). -->
    <key name="start" qpos="0 0 0 0 0" qvel="0 0 0 0 0.050166" ctrl="1300"/>
    <!-- The free scenario's start is rewritten by build_spec from mtc_mujoco.engines.free_geometry.free_start
         (the counter-movement option: initial_foot_angle_rad, initial_body_velocity_m_per_s). -->
  </keyframe>
</mujoco>
