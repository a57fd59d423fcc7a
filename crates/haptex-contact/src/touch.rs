//! Scripted touches (`haptex touch`): fingertip trajectories in virtual time for the
//! gestures and the run that records forces, contact state and events. (Being built; see
//! issue 12.)
