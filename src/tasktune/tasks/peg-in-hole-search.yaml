# Peg-in-hole with the classical peer of tuning: a force-guided spiral search after the insertion, as
# robot controllers ship it (Flexiv's PihSpiral, ConnTact, Franka's Spiral app). A jammed insertion
# presses the peg down and spirals until it drops into the hole, so a few millimetres of error are
# absorbed within one execution, at the cost of seconds of search in every cycle. Otherwise the
# paper's case study (section III-C).
# Frames: an object's frame is the centre of its base on the table; a hole's frame is the
# centre of its opening. Grasp parameters are relative to the *detected* peg frame, insertion
# parameters to the hole frame, so a vision error must be corrected through them.
name: peg-in-hole-search
description: Pick a cylinder and insert it into a hole with 2 mm clearance, searching for the hole by a spiral.

objects:
  peg:
    shape: cylinder
    radius: 0.03
    height: 0.10
    mass: 0.2
    position: [0.5, -0.15]
  hole:
    shape: hole
    radius: 0.032
    depth: 0.07
    position: [0.5, 0.15]
    friction: 0.3              # machined block; the peg's 1.0 is for the fingers (PyBullet multiplies them)

parameters:            # metres
  grasp.x:  {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  grasp.y:  {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  grasp.z:  {default: 0.085, low: 0.05,  high: 0.12, delta_max: 0.01}
  insert.x: {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  insert.y: {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  insert.z: {default: 0.10,  low: 0.07,  high: 0.16, delta_max: 0.01}

actions:
  - name: object_peg_in_hole
    object: peg
    target: hole
    skills:
      - {skill: move_to, name: approach_grasp, frame: peg, offset: [grasp.x, grasp.y, grasp.z], approach: 0.06}
      - {skill: gripper, name: close, command: close, force: 40}
      - {skill: move_to, name: move_above_hole, frame: hole, offset: [insert.x, insert.y, insert.z]}
      # Down until contact: on the floor of the hole, or on its rim when the peg is off the axis.
      - {skill: tactile, name: insert, direction: [0, 0, -1], speed: 0.1, force_limit: 10, max_distance: 0.15}
      # On the rim (the gripper more than 5 cm above the opening): taps of 8 N along a spiral of 2 mm a
      # turn, 2 mm apart at 2 cm/s, until the peg sinks 4 mm; it gives up at a radius of 7 mm.
      - {skill: search, name: search, pitch: 0.002, max_radius: 0.007, speed: 0.02, force: 8.0,
         found_depth: 0.004, time_limit: 15.0, frame: hole, max_height: 0.05, of: tcp}
      # Found, the peg's edge is in the opening: pushed home slowly with up to 20 N, as the arm holds it
      # where the search found it (a compliant wrist would centre it with less).
      - {skill: tactile, name: seat, direction: [0, 0, -1], speed: 0.02, force_limit: 20, max_distance: 0.1,
         depth_check: {frame: hole, max_height: 0.05}}
      - {skill: gripper, name: release, command: open}
      - {skill: move_to, name: retreat, frame: tcp, offset: [0.0, 0.0, 0.05]}

reward: eq6

scenario:
  vision_object: peg
  vision_error: 0.005          # detected peg pose = true pose + U(-5 mm, 5 mm) per axis
  programming_error:           # programmed defaults = defaults + U(-e, e)
    grasp.x: 0.015
    grasp.y: 0.015
    grasp.z: 0.01
    insert.x: 0.01
    insert.y: 0.01
    insert.z: 0.02

# Wrist force/torque histories of the grasp and of the insertion, and the grid recordings of the
# force models (`tasktune record grasp|insertion|peg-in-hole`). Offsets are relative to the correct
# position: each is realised by moving the true object, the robot executing the nominal parameters.
forces:
  phases:
    grasp: [approach_grasp, close, move_above_hole]   # ends at rest above the hole, the peg in hand
    insertion: [insert, search, seat]
  length: 64
  recordings:
    grasp:
      axes: [{parameter: grasp.x, object: peg, axis: x}, {parameter: grasp.y, object: peg, axis: y}]
      phases: [grasp]
      points: 40                 # 1 mm apart: -19.5 ... +19.5 mm
    insertion:
      axes: [{parameter: insert.x, object: hole, axis: x}, {parameter: insert.y, object: hole, axis: y}]
      phases: [insertion]
      points: 40
    peg-in-hole:
      axes: [{parameter: grasp.x, object: peg, axis: x}, {parameter: grasp.y, object: peg, axis: y},
             {parameter: insert.x, object: hole, axis: x}, {parameter: insert.y, object: hole, axis: y}]
      phases: [grasp, insertion]
      points: 8                  # 5 mm apart: -17.5 ... +17.5 mm
      errors: [peg]              # the vision error of the paper: the peg's
