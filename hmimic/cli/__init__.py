"""hmimic.cli"""
