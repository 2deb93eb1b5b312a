"""(modes to come)"""
