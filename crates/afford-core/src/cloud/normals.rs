//! Surface normals (PCL NormalEstimation: PCA over k nearest or radius neighbours, flipped towards the viewpoint).
