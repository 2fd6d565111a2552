dynamics: 0.2
