# The robot starts in the kitchen, but must start in the hall whenever a
# person is there at the start, and the environment chooses that.
regions kitchen, hall
kitchen connects to hall
sensor person_in_hall
the robot starts in kitchen

initially person_in_hall implies in hall
if person_in_hall then next in hall
visit hall
