lidar:
  channels: x
