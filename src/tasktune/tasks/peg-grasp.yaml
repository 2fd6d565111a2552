# Grasp-only variant of peg-in-hole: pick the peg and lift it (used by `tasktune bench sim`).
name: peg-grasp
description: Pick the peg and lift it 12 cm.

objects:
  peg:
    shape: cylinder
    radius: 0.03
    height: 0.10
    mass: 0.2
    position: [0.5, -0.15]

parameters:
  grasp.x: {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  grasp.y: {default: 0.0,   low: -0.04, high: 0.04, delta_max: 0.01}
  grasp.z: {default: 0.085, low: 0.05,  high: 0.12, delta_max: 0.01}

actions:
  - name: object_pick
    object: peg
    skills:
      - {skill: move_to, name: approach_grasp, frame: peg, offset: [grasp.x, grasp.y, grasp.z], approach: 0.06}
      - {skill: gripper, name: close, command: close, force: 40}
      - {skill: move_to, name: lift, frame: peg, offset: [0.0, 0.0, 0.2]}

scenario:
  vision_object: peg
