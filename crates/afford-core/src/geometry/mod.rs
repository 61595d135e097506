//! The analytic ray core every sensor casts through: rays against every scene shape in any
//! pose, with a parry reference path it must equal.
