episode:
  duration_s: 5e16
