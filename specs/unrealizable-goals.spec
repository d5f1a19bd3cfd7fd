# Each goal alone is easy, but the memory flag can only change while the
# button is pressed, and the environment may never press it.
regions kitchen, hall
kitchen connects to hall
sensor button
memory flag
the robot starts in kitchen

if not button then (flag iff next flag)
infinitely often flag
infinitely often not flag
visit hall
