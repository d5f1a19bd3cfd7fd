# Fetch two objects to two places: the cup from the kitchen to the living room,
# the book from the living room to the bedroom. The robot carries one thing at
# a time; grabbing and dropping always succeed.

map "../maps/house.yaml"
include "house-rules.spec"

sensor has_cup, has_book
action grab cup, drop cup, grab book, drop book
memory cup_delivered, book_delivered

initially not has_cup and not has_book
initially not cup_delivered and not book_delivered

# The world: the hand holds what was grabbed until it is dropped.
after the robot grabs cup, has_cup
after the robot drops cup, not has_cup
assume if has_cup and not drop cup then next has_cup
assume if not has_cup and not grab cup then next not has_cup
after the robot grabs book, has_book
after the robot drops book, not has_book
assume if has_book and not drop book then next has_book
assume if not has_book and not grab book then next not has_book

# Where each object is picked up and put down; one thing at a time.
never grab cup unless next to cup and not has_book and not cup_delivered
never grab book unless next to book and not has_cup and not book_delivered
never drop cup unless has_cup and in living_room
never drop book unless has_book and in bedroom
never (grab cup and grab book)
always avoid bathroom

# The robot remembers a delivery once made, and only then.
always (next cup_delivered iff (cup_delivered or drop cup))
always (next book_delivered iff (book_delivered or drop book))

# Both deliveries, and then stay done.
infinitely often cup_delivered
infinitely often book_delivered
