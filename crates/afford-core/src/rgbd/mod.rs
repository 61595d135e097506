//! Seed 002's RGB-D rig: a Kinect depth + colour camera and an HD colour camera, rendered
//! from any 6-DoF pose through the analytic ray core in [`crate::geometry`].
