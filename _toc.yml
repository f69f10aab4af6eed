# Table of contents of the normlab book (Jupyter Book 1.x)
format: jb-book
root: book/intro
parts:
  - caption: The model
    numbered: true
    chapters:
      - file: book/01_norms_and_teaching
      - file: book/02_mdps_and_gridworlds
      - file: book/03_softmax_value_iteration
      - file: book/04_learning_from_feedback
      - file: book/05_teachers
      - file: book/06_metrics
      - file: book/07_abstraction
  - caption: Experiments and practice
    numbered: true
    chapters:
      - file: book/08_experiments
      - file: book/09_teach_the_robot
      - file: book/10_open_questions
      - file: book/11_class_study
  - caption: Reference
    chapters:
      - file: book/faithful
      - file: book/glossary
      - file: book/notation
      - file: book/references
