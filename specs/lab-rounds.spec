# A world without a map: an office floor declared in the spec itself.
# The robot does rounds of the lab and the office and goes to its dock to
# charge when the battery runs low; it stays out of the lab while the alarm
# sounds.

regions dock, corridor, office, lab
corridor connects to dock, office
door lab_door between corridor and lab

sensor battery_low, alarm
action open lab_door
robot variable mode: rounds, charging

the robot starts in dock
initially lab_door is closed and not battery_low and not alarm

# The world: the door opens when the robot opens it; charging at the dock
# restores the battery; the alarm does not sound for ever.
after the robot opens lab_door, lab_door is open
assume if in dock and mode is charging then next not battery_low
assume infinitely often not alarm

never open lab_door unless in any of (corridor, lab)
# the robot charges exactly when it is docked
always (mode is charging iff in dock)
if alarm then the robot never moves to lab

when battery_low, go to dock
when not battery_low, visit lab
when not battery_low, visit office
