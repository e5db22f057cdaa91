"""The planar 3-RPR: ``spec`` (names, layout), ``equations`` (interval models written once), ``point``
(float models, forward kinematics), ``model`` (the ``RobotModel``).  Nothing is imported here: the
configuration reads ``spec`` alone."""
