//! Euclidean cluster extraction (PCL EuclideanClusterExtraction).
