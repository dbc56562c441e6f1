//! The trajectory problem behind each primitive, solved by sequential convex programming.
