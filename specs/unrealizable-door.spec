# The robot must keep visiting the bedroom, but nothing is assumed about the
# bedroom door: the environment may keep it closed forever.
regions kitchen, hall, bedroom
door bedroom_door between hall and bedroom
kitchen connects to hall
sensor person_in_hall
the robot starts in kitchen

if person_in_hall then next not in kitchen
visit kitchen
visit bedroom
assume infinitely often not person_in_hall
