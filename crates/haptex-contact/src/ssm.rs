//! The small-scale model (SSM): the patch of cloth under a fingertip on the suspended
//! cloth, at 1 kHz, coupled to the LSM. (Being built; see issue 12.)
