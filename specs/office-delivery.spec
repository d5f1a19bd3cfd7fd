# Deliveries on the office floor of maps/office.yaml (20 rooms, 15 doors).
#
# The robot fetches the parcel from the supply cabinet in the mail room, puts it
# in the out tray at reception, and keeps doing rounds of the meeting room and
# the corner offices. Anyone on the floor may close any door at any time (except
# one the robot has just opened), and the robot opens doors and containers as it
# needs them. The rules quantify over the map: one clause per door, container or
# object, "it" naming the one the clause is about.

map "../maps/office.yaml"

action open each door, open each container
action grab parcel, put parcel in out_tray
sensor has_parcel

the robot starts in reception
initially not has_parcel

# The floor's rules, for every door and container: opening one makes it open
# next; the robot opens only what it is next to and grabs only from an open
# container it is next to.
after the robot opens each door, it is open
after the robot opens each container, it is open
never open each door unless next to it
never open each container unless next to it
never grab each object in supply_cabinet unless next to it and its container is open

# The parcel: held once grabbed until it is put down, and put down where it is
# put; a grab at the open cabinet eventually succeeds.
assume if has_parcel and not put parcel in out_tray then next has_parcel
assume if not has_parcel and not grab parcel then next not has_parcel
infinitely often, if the robot grabs parcel while supply_cabinet is open, has_parcel
after the robot puts parcel in out_tray, parcel is in out_tray and not has_parcel
assume if parcel is in out_tray then next parcel is in out_tray
never put parcel in out_tray unless has_parcel and next to out_tray and out_tray is open
if parcel is in out_tray then never grab parcel

# The server room is off limits.
always avoid server_room

# The errand, then the rounds.
infinitely often (parcel is in out_tray and in reception)
visit each of meeting_room, office_1, office_8, office_11
