"""The scenes and studies: read parameters, run, write results/<study>/…"""
