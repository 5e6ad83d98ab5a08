# malformed: a list of files instead of a course mapping
- braking.yaml
- slalom.yaml
