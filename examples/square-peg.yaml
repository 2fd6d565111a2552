# A square peg with 2 mm of clearance per side: peg-in-hole with a 60 mm square box in a 64 mm square
# hole (examples/square-peg-grasped.yaml is the same task with the pick stage's goal declared as
# 'grasped'). A flat-sided part's pick stage goes on by default until the part is held as its fit
# allows ('aligned': picked within the fit's clearance of its axis, turned by no more than keeps half
# of it); here that costs executions the insertion does not need (README, "Table 3").
name: square-peg
description: Pick a 60 mm square peg and insert it into a 64 mm square hole (2 mm per side).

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
