map:
  resolution: 1e-6
