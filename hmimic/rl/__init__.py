"""hmimic.rl"""
