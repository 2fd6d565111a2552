dynamics: 0.5
