"""hmimic.io"""
