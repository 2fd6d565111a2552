"""The one place that decides an outcome: from an action's end state (read off a simulator's truth, or
predicted by the fictitious cell) to its flags, success, failure and the rewards of eq. (6) and (7)."""
