"""The DexTAR five-bar: ``spec`` (names, layout, checks), ``equations`` (interval models written once),
``point`` (float models), ``model`` (the ``RobotModel``).  Nothing is imported here: the configuration
reads ``spec`` alone."""
