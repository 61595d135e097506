"""Tests of afford.cloud; PCL fixtures via ``from .pcl_fixtures import cases, load``."""
