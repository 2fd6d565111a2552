"""A task executed: skills as py_trees behaviours on a cell, the tree of actions, one execution and its
result."""
