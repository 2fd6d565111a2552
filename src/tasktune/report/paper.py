"""The paper's values that the report sets beside ours, in one place.

Source: "Evaluating Task Optimization and Reinforcement Learning Models in Robotic Task
Parameterization" (the copy in shared/spec/paper.md). Table 1 is only captioned in our copy
("RL model summary"): its cells are taken from the model descriptions of section III-D (1-4).
Table 2's values are the ones the text of section IV-A states per model (Figures 5-9), the
assembly's insertion models those of section IV-D (Figures 10-12). The efficiency figure is
section IV-C's ("RL models have an efficiency better than 95 %", also in the abstract and V).
"""

from __future__ import annotations

NOT_STATED = "not stated"

# Table 1 (section III-D): inputs, observation, action, reward, training environment of the five models.
TABLE1 = [
    {
        "model": "position", "label": "Position",
        "inputs": "the skill parameters and the physical quantities they produce (no reward: it only trains)",
        "observation": "current grasp and insertion parameters, and the grasp and insertion positions they give",
        "action": "parameter variation in [-1, 1], times the maximum variation δmax of the hill climber",
        "reward": "eq. (6), in [-1, 1]: not grasped [-1, -0.3], collision [-0.3, 0.3], grasped [0.3, 1]",
        "environment": "fictitious (no simulation), reproducing eq. (6) against the parameters; "
                       "trained without vision-system errors (III-D 1, IV-A)",
    },
    {
        "model": "generic-position", "label": "Generic position",
        "inputs": "as Position, plus the object's type and dimensions",
        "observation": "parameters, positions, object type (box, cylinder, cone, sphere) and dimensions",
        "action": "parameter variation in [-1, 1] × δmax",
        "reward": "eq. (6)",
        "environment": "fictitious, objects of several types and sizes; without vision-system errors (III-D 2)",
    },
    {
        "model": "grasp-forces", "label": "Grasping forces",
        "inputs": "parameters, positions and the force history of the grasp",
        "observation": "grasp parameters, positions and the recorded grasp force history, interpolated",
        "action": "grasp parameter variation in [-1, 1] × δmax",
        "reward": "eq. (7): [0, 1] in the recorded range (distance to the correct position), "
                  "[-1, 0] outside (distance to the theoretical one)",
        "environment": "fictitious, from PyBullet recordings on a ±2 cm grid, 1 mm apart (1600 positions); "
                       "with vision-system errors (III-D 3)",
    },
    {
        "model": "insertion-forces", "label": "Insertion forces",
        "inputs": "parameters, positions and the force history of the insertion",
        "observation": "insertion parameters, positions and the recorded insertion force history, interpolated",
        "action": "insertion parameter variation in [-1, 1] × δmax",
        "reward": "eq. (7)",
        "environment": "fictitious, from recordings on the same grid, inserted with a perfect grasp; "
                       "with vision-system errors (III-D 3)",
    },
    {
        "model": "peg-in-hole-forces", "label": "Peg-in-hole forces",
        "inputs": "parameters, positions and the force histories of the grasp and of the insertion",
        "observation": "grasp and insertion parameters, positions and both recorded force histories",
        "action": "variation of all grasp and insertion parameters in [-1, 1] × δmax",
        "reward": "eq. (7)",
        "environment": "fictitious, from whole-task recordings on a ±2 cm grid 5 mm apart "
                       "(64 points per position, 4096 combinations); with vision-system errors (III-D 4)",
    },
]

# Table 2 (section IV-A, per model; IV-D for the assembly's insertion models). `figure`: the paper's
# figure of its learning results (Figures 5-12).
TABLE2 = [
    {"model": "position", "label": "Position", "figure": 5,
     "simulation_time": "0 (no simulation)", "learning_steps": "~100,000", "learning_time": "7 min",
     "programming_error_goal": "yes", "vision_error_goal": "no", "required_steps": "~2",
     "figure_text": "success after only 100,000 steps (7 minutes); episodes down to about two steps"},
    {"model": "generic-position", "label": "Generic position", "figure": 6,
     "simulation_time": "0 (no simulation)", "learning_steps": "2,250,000 (success rate 1 first at ~1,250,000)",
     "learning_time": "160 min", "programming_error_goal": "yes", "vision_error_goal": "no",
     "required_steps": "~3 (mean)",
     "figure_text": "success rate 1 at ~1,250,000 steps, stable at ~2,250,000 (160 minutes); 3 steps on average"},
    {"model": "grasp-forces", "label": "Grasping forces", "figure": 7,
     "simulation_time": "250 min (recording)", "learning_steps": "45,000 (stable at 90,000)",
     "learning_time": NOT_STATED, "programming_error_goal": "yes", "vision_error_goal": "yes",
     "required_steps": "< 15",
     "figure_text": "success rate 1 after 45,000 steps, stable after 90,000; fewer than 15 steps"},
    {"model": "insertion-forces", "label": "Insertion forces", "figure": 8,
     "simulation_time": "300 min (recording)", "learning_steps": "52,000", "learning_time": NOT_STATED,
     "programming_error_goal": "yes", "vision_error_goal": "yes", "required_steps": "< 14",
     "figure_text": "success after 52,000 steps, stable; fewer than 14 steps"},
    {"model": "peg-in-hole-forces", "label": "Peg-in-hole forces", "figure": 9,
     "simulation_time": "1400 min (recording)", "learning_steps": "375,000", "learning_time": "300 min",
     "programming_error_goal": "yes", "vision_error_goal": "yes", "required_steps": "~5 (mean)",
     "figure_text": "stable success rate 1 after 375,000 steps (300 minutes); 5 steps per episode on average"},
    {"model": "assembly-container-insertion", "label": "Assembly: container bottom insertion", "figure": 10,
     "simulation_time": NOT_STATED, "learning_steps": "4,000-5,000", "learning_time": NOT_STATED,
     "programming_error_goal": NOT_STATED, "vision_error_goal": NOT_STATED, "required_steps": NOT_STATED,
     "figure_text": "4,000-5,000 learning steps for the two container parts"},
    {"model": "assembly-hexagon-insertion", "label": "Assembly: internal object (hexagon) insertion", "figure": 11,
     "simulation_time": NOT_STATED, "learning_steps": "20,000", "learning_time": NOT_STATED,
     "programming_error_goal": NOT_STATED, "vision_error_goal": NOT_STATED, "required_steps": NOT_STATED,
     "figure_text": "20,000 learning steps for the internal object"},
    {"model": "assembly-lid-insertion", "label": "Assembly: container lid insertion", "figure": 12,
     "simulation_time": NOT_STATED, "learning_steps": "4,000-5,000", "learning_time": NOT_STATED,
     "programming_error_goal": NOT_STATED, "vision_error_goal": NOT_STATED, "required_steps": NOT_STATED,
     "figure_text": "4,000-5,000 learning steps for the two container parts"},
]

# Section IV-C (and the abstract, section V): "RL models have an efficiency better than 95 %": the
# force models' steps per process against the TOF hill climber's iterations (Table 3 of [4]).
EFFICIENCY = 0.95
EFFICIENCY_TEXT = ("RL models improve task optimization efficiency by 95 % (abstract); \"the other models have a much "
                   "lower number of steps per process than can be achieved using TOF. RL models have an efficiency "
                   "better than 95 %\" (section IV-C), the Position models left aside as they only partially meet "
                   "the requirements.")

# Table 3 (section IV-B, from [4]): its numbers are not legible in our copy of the paper.
TABLE3_NOTE = ("The paper's Table 3 (TOF Algorithms 1-4, 20 processes each, at most 500 iterations) is not legible "
               "in our copy of the paper, so its numbers are not set beside ours.")

# What our Table 2 figures mean (the paper defines none of them beyond its names).
TABLE2_DEFINITIONS = (
    "Learning steps: the first periodic evaluation (100 fresh episodes every eval_freq steps) from which every later "
    "one, to the end of the training, succeeded in all its episodes; a training that never got there is beyond its "
    "budget. Required steps: executions of the model's proposals until success, the first look counted for a force "
    "model, in the fictitious env without vision errors: the median, mean and maximum of the successful episodes "
    "(the paper's way), then the median with every failed episode counted at the episode cap. With vision errors "
    "and in PyBullet, in either condition: the four conditions' table below. Success rates carry Wilson 95 % "
    "intervals; figures over training seeds, the median and [min, max].")

# Figure 3 (section III-C): the working environment at the task's three moments.
FIGURE3_LABELS = ["(a) initial state", "(b) grasping", "(c) insertion"]

# Figure 4 (section III-C1): the multi-action task's objects and desired final configuration.
FIGURE4_LABELS = ["holder A, container B, hexagon C, lid D", "B inserted in A", "C inserted in B",
                  "D placed on C and B"]
