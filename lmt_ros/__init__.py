"""lmt_ros: the ROS 2 adapter around lmt_core (node, message conversion, tools).

It knows no aerodynamics: it turns messages into engine inputs, calls the
engine and turns engine outputs into messages.  See docs/node.md.
"""
