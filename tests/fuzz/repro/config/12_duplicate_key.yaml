map:
  resolution: 0.3
  resolution: 0.4
