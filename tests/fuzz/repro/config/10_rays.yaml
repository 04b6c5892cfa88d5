lidar:
  channels: 100000
  azimuth_samples: 100000
