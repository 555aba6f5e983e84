"""What the machine and its gait are: the robot, the gait and its swing laws, input
checks, robot files, the integration rule over phases and the output catalogue.
Plain Python and numpy; nothing here compiles."""
