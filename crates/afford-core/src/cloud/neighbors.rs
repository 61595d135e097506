//! K nearest and radius neighbours over the finite points of a cloud (kiddo k-d tree).
