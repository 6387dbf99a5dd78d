"""hmimic.stages"""
