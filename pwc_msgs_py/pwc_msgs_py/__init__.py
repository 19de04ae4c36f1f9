"""pwc_msgs_py: the ROS contract of the PWC virtual leash, in code.

Topic names, QoS, frame conversions (ENU/NED, FLU/FRD), geodesy about the datum,
message builders/parsers, parameter specs and the node-shell helpers.
"""
