"""hmimic.eval"""
