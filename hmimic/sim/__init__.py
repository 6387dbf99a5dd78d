"""hmimic.sim"""
