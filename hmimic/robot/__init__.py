"""hmimic.robot"""
