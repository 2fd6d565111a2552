# The square peg of examples/square-peg.yaml with its stages declared: the pick stage ends once the
# peg is grasped, as the paper's pick goal, however off-centre; the place stage then corrects the rest.
name: square-peg-grasped
description: The square peg of square-peg.yaml, its pick stage tuned only until the peg is grasped.

objects:
  peg:
    shape: box
    size: [0.06, 0.06, 0.10]
    mass: 0.2
    position: [0.5, -0.15]
  hole:
    shape: hole
    radius: 0.032
    profile: square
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
    stages:                  # declared: the pick goal is the paper's "grasped", not "aligned"
      - {parameters: [grasp.x, grasp.y, grasp.z], goal: grasped}
      - {parameters: [insert.x, insert.y, insert.z], goal: success}
    skills:
      - {skill: move_to, name: approach_grasp, frame: peg, offset: [grasp.x, grasp.y, grasp.z], approach: 0.06}
      - {skill: gripper, name: close, command: close, force: 40}
      - {skill: move_to, name: move_above_hole, frame: hole, offset: [insert.x, insert.y, insert.z]}
      # The gripper must get within 5 cm of the opening (peg at least 3.5 cm deep), else the peg
      # jammed on the rim and is not released there.
      - {skill: tactile, name: insert, direction: [0, 0, -1], speed: 0.1, force_limit: 10, max_distance: 0.15,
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
