# One axis of a truth frame.

uint32 axis
float64 position
float64 velocity
float64 acceleration
