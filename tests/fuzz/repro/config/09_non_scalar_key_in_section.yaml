map:
  ? [a]
  : 1
