"""hmimic.retarget"""
