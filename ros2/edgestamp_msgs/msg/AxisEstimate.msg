# One estimator's result for one axis: an Estimate without the frame's common fields.

uint32 axis
uint16 estimator  # index into EstimateFrame.estimators
uint16 reserved
uint32 status
uint32 events_used
uint32 skip
uint32 events_rejected
float64 position
float64 velocity
float64 acceleration
