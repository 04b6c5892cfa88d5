lidar:
  vertical_angles_deg: [-15, -5, 5, 15]
  azimuth_samples: 512
render: {width: 256, height: 256}
limits: {max_world_extent_m: 500}
