# Whenever the alarm sounds the robot may be in no room at all: its safety
# rules deadlock, whatever its goals.
regions kitchen, hall, bedroom
kitchen connects to hall
hall connects to bedroom
sensor alarm, person_in_hall
the robot starts in kitchen
initially not alarm

if alarm then not in kitchen
if alarm then not in hall
if person_in_hall then not in hall
if alarm then not in bedroom
visit bedroom
visit kitchen
