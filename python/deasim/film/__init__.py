"""The film as a material: lab test files, the specimen of a test (the
FMU's own C, through libdeafilm), and the identification of the film's
constants from such tests (`deasim identify` and `deasim predict`)."""
