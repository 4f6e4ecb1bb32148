"""Excitation: roads in space, speed in time, and the wheel inputs they make together."""
