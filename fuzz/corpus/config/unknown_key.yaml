extends: ../../configs/default.yaml
controler: {plugin: scurve}
