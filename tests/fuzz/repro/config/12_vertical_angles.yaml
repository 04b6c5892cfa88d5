lidar:
  vertical_angles_deg: [1000, -1000]
