# The Qt widgets of the operator console (vgt::widgets), thin views over vgt::core.
