# The PCL oracle generator (not part of afford's build; see README.md). Needs libpcl-dev (1.13).
# pkg-config rather than CMake: PCL's CMake config drags in VTK's, which fails on Debian 12.
PCL_MODULES := pcl_common pcl_kdtree pcl_search pcl_octree pcl_features pcl_filters pcl_segmentation
CXXFLAGS ?= -O2 -Wall -Wextra

build/generate: generate.cpp
	mkdir -p build
	$(CXX) -std=c++17 $(CXXFLAGS) -o $@ $< $$(pkg-config --cflags --libs $(PCL_MODULES))

.PHONY: clean
clean:
	rm -rf build
