render:
  width: 100000
  height: 100000
