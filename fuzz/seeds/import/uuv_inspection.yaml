# A UUV Simulator waypoint set (the format of uuv_control_utils' waypoint files, read by
# uuv_waypoints.WaypointSet.read_from_file): frame `world` is ENU (x east, y north, z up),
# so z = -8 is 8 m deep. Headings are radians in that frame.
inertial_frame_id: world
waypoints:
  -
    point: [5, 20, -8]
    max_forward_speed: 0.5
    heading: 0
    use_fixed_heading: False
  -
    point: [30, 40, -10]
    max_forward_speed: 0.5
    heading: 0
    use_fixed_heading: False
  -
    point: [55, 25, -10]
    max_forward_speed: 0.5
    heading: 0
    use_fixed_heading: False
  -
    point: [50, 0, -8]
    max_forward_speed: 0.5
    heading: -1.5707963
    use_fixed_heading: True
